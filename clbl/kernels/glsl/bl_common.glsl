/* clbl band-limited primitive library, GLSL: shared helpers.
 *
 * Mirrors its OpenCL twin clbl/kernels/bl_common.cl operation for operation (scalar float
 * instead of lanef lanes; select(a, b, c) becomes c ? b : a).  Include first, before any
 * bl_<fn>.glsl; the file has no #version line, so it compiles under "#version 330 core" and
 * under "#version 300 es" (after "precision highp float; precision highp int;").
 * Kernels are variance-matched to w: Gaussian sigma = w, box half-width sqrt(3) w,
 * tent half-width sqrt(6) w.  Every primitive returns f(x) exactly where w <= 1e-7 and
 * evaluates its blurred branch on a safe w there, so nothing divides by zero.
 * Formulas follow clbl/bandlimit/primitives.py.
 *
 * GLSL has no erf/erfc, so this file defines clbl_erf and clbl_erfc (below), and GLSL's sinh
 * has no accuracy guarantee (it may be (e^u - e^-u)/2, which cancels for small u), so
 * clbl_bl_sinhc uses a series below |u| = 0.5 instead of OpenCL's sinh. */
#ifndef CLBL_BL_COMMON_GLSL
#define CLBL_BL_COMMON_GLSL

const float CLBL_BL_TINY_W = 1e-7;
const float CLBL_BL_SQRT3 = 1.7320508075688772;
const float CLBL_BL_SQRT6 = 2.449489742783178;
const float CLBL_BL_INV_SQRT_2PI = 0.3989422804014327;
const float CLBL_BL_SQRT1_2 = 0.7071067811865476;
const float CLBL_BL_PI = 3.141592653589793;
const float CLBL_BL_1_PI = 0.3183098861837907;
/* the largest n clbl_bl_ipow and the pown primitives accept (GLSL loops need constant bounds) */
const int CLBL_BL_MAX_POWN = 64;

/* 5-point Gauss-Legendre nodes and weights on [0, 1] (wide Gaussian sat, smooth) */
const float clbl_bl_gl5_t[5] = float[5](4.691007703e-02, 2.307653449e-01, 5.000000000e-01,
                                        7.692346551e-01, 9.530899230e-01);
const float clbl_bl_gl5_c[5] = float[5](1.184634425e-01, 2.393143352e-01, 2.844444444e-01,
                                        2.393143352e-01, 1.184634425e-01);

/* ---- erf / erfc ------------------------------------------------------------------------
 * |x| < 0.84375: erf(x) = x P(x^2), P the degree-6 Chebyshev interpolant of erf(sqrt s)/sqrt s
 *   on s in [0, 0.84375^2] (relative error 1.3e-10), erfc = 1 - erf.
 * |x| >= 0.84375: erfc(z) = t exp(-z^2 + G(t)), t = 1 / (1 + z/2) (the form of Numerical
 *   Recipes' erfcc), G the degree-10 Chebyshev interpolant of log(erfc(z) / t) + z^2 on
 *   z in [0.84375, 12] (absolute error 2.7e-10 in the exponent, so relative in erfc);
 *   exp(-z^2) is split as exp(-h^2) exp(-(z - h)(z + h)), h = z rounded down to 1/256, so
 *   h^2 is exact, and exp(-h^2) is range-reduced (clbl_exp_reduced), so the tail keeps its
 *   relative accuracy; z is capped at 12 (erfc(12) = 1e-64 underflows to 0).  erf = 1 - erfc, erfc(-z) = 2 - erfc(z).
 * Coefficients fitted in float64 for clbl.  Measured in float32 (Mesa llvmpipe, against
 * math.erf/erfc; tests/test_glsl_primitives.py): erf 1.5e-7, erfc 1.6e-7 absolute over all x
 * (the bound is 2e-7), erfc(x) relative 6e-7 for 0 < x <= 9 (erfc(9) = 4e-37, still normal). */
const float CLBL_ERF_SPLIT = 0.84375;

float clbl_erf_series(float x)
{
    float s = x * x;
    float p = 8.889625952e-05;
    p = p * s - 8.255120994e-04;
    p = p * s + 5.210120417e-03;
    p = p * s - 2.686276842e-02;
    p = p * s + 1.128375164e-01;
    p = p * s - 3.761263713e-01;
    p = p * s + 1.128379167e+00;
    return x * p;
}

/* exp(a) for -150 <= a <= 0 with relative error of a few ulp: GPU exp is often exp2(a log2 e),
 * whose rounded product costs |a| 2^-24 relative.  Cody-Waite: a = k ln2 + r, ln2 split as
 * 0.693359375 (exact times k) - 2.12194440e-4, |r| <= ln2/2; 2^k built from its bits in two
 * halves (each >= 2^-104, so both normal; the product underflows gracefully). */
float clbl_exp_reduced(float a)
{
    float k = floor(a * 1.4426950408889634 + 0.5);
    float r = (a - k * 0.693359375) + k * 2.12194440e-4;
    float k1 = floor(0.5 * k);
    return exp(r) * intBitsToFloat((int(k1) + 127) << 23) * intBitsToFloat((int(k - k1) + 127) << 23);
}

/* erfc(z) for z >= 0.84375 */
float clbl_erfc_tail(float z)
{
    z = min(z, 12.0);
    float t = 1.0 / (1.0 + 0.5 * z);
    float g = 2.282601824e-01;
    g = g * t - 7.603020023e-01;
    g = g * t + 7.885750760e-01;
    g = g * t - 4.156824541e-02;
    g = g * t - 2.739249627e-01;
    g = g * t - 7.568895246e-03;
    g = g * t - 1.352749626e-01;
    g = g * t + 9.394330913e-02;
    g = g * t + 3.736251506e-01;
    g = g * t + 1.000099263e+00;
    g = g * t - 1.265515191e+00;
    float h = floor(z * 256.0) * (1.0 / 256.0);
    return t * (clbl_exp_reduced(-h * h) * exp(g - (z - h) * (z + h)));
}

float clbl_erf(float x)
{
    float z = abs(x);
    if (z < CLBL_ERF_SPLIT)
        return clbl_erf_series(x);
    float v = 1.0 - clbl_erfc_tail(z);
    return x < 0.0 ? -v : v;
}

float clbl_erfc(float x)
{
    float z = abs(x);
    if (z < CLBL_ERF_SPLIT)
        return 1.0 - clbl_erf_series(x);
    float v = clbl_erfc_tail(z);
    return x < 0.0 ? 2.0 - v : v;
}

/* ---- shared helpers (as bl_common.cl) ----------------------------------------------------- */

/* w where w > 1e-7, else 1 (keeps the discarded branch finite) */
float clbl_bl_safe_w(float w)
{
    return w <= CLBL_BL_TINY_W ? 1.0 : w;
}

/* f(x) exactly where w <= 1e-7, the blurred value elsewhere */
float clbl_bl_pick(float exact, float blurred, float w)
{
    return w <= CLBL_BL_TINY_W ? exact : blurred;
}

/* x^n by repeated multiplication, 0 <= n <= CLBL_BL_MAX_POWN */
float clbl_bl_ipow(float x, int n)
{
    float p = 1.0;
    for (int i = 0; i < CLBL_BL_MAX_POWN; ++i) {
        if (i >= n)
            break;
        p *= x;
    }
    return p;
}

/* E[(u - e)^j] for any zero-mean kernel of variance w^2, j <= 3 */
float clbl_bl_ramp_poly(float u, float w, int j)
{
    if (j == 0) return 1.0;
    if (j == 1) return u;
    if (j == 2) return u * u + w * w;
    return u * u * u + 3.0 * u * w * w;
}

/* R_j(u) = E[(u - e)+^j], e ~ N(0, w^2): partial moments of N(u, w^2) */
float clbl_bl_ramp_gauss(float u, float w, int j)
{
    float z = u / w;
    float P = 0.5 * clbl_erfc(-z * CLBL_BL_SQRT1_2);
    float p = CLBL_BL_INV_SQRT_2PI * exp(-0.5 * z * z);
    float w2 = w * w;
    if (j == 0) return P;
    if (j == 1) return u * P + w * p;
    if (j == 2) return (u * u + w2) * P + u * w * p;
    return (u * u * u + 3.0 * u * w2) * P + (u * u + 2.0 * w2) * w * p;
}

/* box: (u + a)^(j+1) / (2a(j+1)) inside |u| < a, 0 left, moments right */
float clbl_bl_ramp_box(float u, float w, int j)
{
    float a = CLBL_BL_SQRT3 * w;
    float inside = clbl_bl_ipow(u + a, j + 1) / ((2.0 * float(j + 1)) * a);
    float r = u < a ? inside : clbl_bl_ramp_poly(u, w, j);
    return u <= -a ? 0.0 : r;
}

/* tent: [(u + T)^(j+2) - 2 u+^(j+2)] / ((j+1)(j+2) T^2) inside |u| < T */
float clbl_bl_ramp_tent(float u, float w, int j)
{
    float t = CLBL_BL_SQRT6 * w;
    float inside = (clbl_bl_ipow(u + t, j + 2) - 2.0 * clbl_bl_ipow(max(u, 0.0), j + 2))
                   / (float((j + 1) * (j + 2)) * t * t);
    float r = u < t ? inside : clbl_bl_ramp_poly(u, w, j);
    return u <= -t ? 0.0 : r;
}

/* f = 0 left of 0 and 1 right of 1: exact outside the support of half-width h */
float clbl_bl_clip01(float v, float x, float h)
{
    v = x + h <= 0.0 ? 0.0 : v;
    return x - h >= 1.0 ? 1.0 : v;
}

/* sin u / u (1 - u^2/6 near 0) */
float clbl_bl_sinc(float u)
{
    bool small = abs(u) < 1e-3;
    float s = small ? 1.0 : u;
    return small ? 1.0 - u * u * (1.0 / 6.0) : sin(s) / s;
}

/* sinh u / u: Taylor series to u^8 for |u| < 0.5 (truncation < 3e-11; equals OpenCL's
 * 1 + u^2/6 to float32 below 1e-3), (e^u - e^-u) / 2u above, where it does not cancel */
float clbl_bl_sinhc(float u)
{
    float u2 = u * u;
    float series = 1.0 + u2 * (1.0 / 6.0 + u2 * (1.0 / 120.0 + u2 * (1.0 / 5040.0 + u2 * (1.0 / 362880.0))));
    float s = abs(u) < 0.5 ? 1.0 : u;
    return abs(u) < 0.5 ? series : (0.5 * (exp(s) - exp(-s))) / s;
}

#endif /* CLBL_BL_COMMON_GLSL */
