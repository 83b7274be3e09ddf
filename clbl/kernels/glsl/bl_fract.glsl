/* Band-limited fract x = x - floor(x), GLSL; mirrors its OpenCL twin clbl/kernels/bl_fract.cl
 * (needs bl_common.glsl).  fract^ is 1-periodic, so x is reduced to r = x - roundEven(x) in
 * [-1/2, 1/2] first (OpenCL rint; exact in floating point; the jump sits at r = 0, so float32
 * depends on |x| only through the rounding of x itself).
 *   near: fract^ = r + P(e > r) + P(e > 1 + r) - P(e > 1 - r)
 *         (floor^ = n - 2 + sum CDF(r - k), k in {-1, 0, 1}), exact for box/tent with
 *         half-width <= 1.5, used up to 1;
 *   wide box:  1/2 + [h(fract(r + a)) - h(fract(r - a))] / 4a,                 h(f) = f(f - 1);
 *   wide tent: 1/2 + [g(fract(r + T)) - 2g(fract r) + g(fract(r - T))] / 12T^2, g(f) = f(2f-1)(f-1)
 *         (Heckbert's F1, F2 with their polynomial parts differenced exactly);
 *   Gaussian: the near form below w = 0.25 (drops integers beyond n +- 1: error <= 1e-9),
 *         1/2 - sum_{n=1..3} exp(-2 pi^2 n^2 w^2) sin(2 pi n r) / (pi n) above (error <= 2.1e-10;
 *         OpenCL's sinpi(2n r) is sin(2 pi n r) here, |2 pi n r| <= 3 pi).
 * The OpenCL macro CLBL_BL_FRACT_NEAR is one function per kernel here.
 * See clbl/bandlimit/primitives.py: fract_blur for the measurements behind the switch. */
#ifndef CLBL_BL_FRACT_GLSL
#define CLBL_BL_FRACT_GLSL

const float CLBL_BL_FRACT_SWITCH_W = 0.25;

float clbl_bl_fract_exact(float x)
{
    return x - floor(x);
}

/* r + P(e > r) + P(e > 1 + r) - P(e > 1 - r), P(e > u) = R_0(-u) */
float clbl_bl_fract_near_gauss(float r, float s)
{
    return r + clbl_bl_ramp_gauss(-r, s, 0) + clbl_bl_ramp_gauss(-1.0 - r, s, 0)
           - clbl_bl_ramp_gauss(r - 1.0, s, 0);
}

float clbl_bl_fract_near_box(float r, float s)
{
    return r + clbl_bl_ramp_box(-r, s, 0) + clbl_bl_ramp_box(-1.0 - r, s, 0)
           - clbl_bl_ramp_box(r - 1.0, s, 0);
}

float clbl_bl_fract_near_tent(float r, float s)
{
    return r + clbl_bl_ramp_tent(-r, s, 0) + clbl_bl_ramp_tent(-1.0 - r, s, 0)
           - clbl_bl_ramp_tent(r - 1.0, s, 0);
}

float clbl_bl_fract_gauss(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float r = x - roundEven(x);
    float near = clbl_bl_fract_near_gauss(r, s);
    float q = -2.0 * CLBL_BL_PI * CLBL_BL_PI * s * s;
    float series = 0.5;
    for (int n = 1; n <= 3; ++n) {
        float fn = float(n);
        series -= exp(q * (fn * fn)) * sin((2.0 * CLBL_BL_PI * fn) * r) * (CLBL_BL_1_PI / fn);
    }
    return clbl_bl_pick(clbl_bl_fract_exact(x), s < CLBL_BL_FRACT_SWITCH_W ? near : series, w);
}

float clbl_bl_fract_box(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float a = CLBL_BL_SQRT3 * s;
    float r = x - roundEven(x);
    float near = clbl_bl_fract_near_box(r, s);
    float fp = clbl_bl_fract_exact(r + a), fm = clbl_bl_fract_exact(r - a);
    float wide = 0.5 + (fp * (fp - 1.0) - fm * (fm - 1.0)) / (4.0 * a);
    return clbl_bl_pick(clbl_bl_fract_exact(x), a <= 1.0 ? near : wide, w);
}

float clbl_bl_fract_g(float f)
{
    return f * (2.0 * f - 1.0) * (f - 1.0);
}

float clbl_bl_fract_tent(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float t = CLBL_BL_SQRT6 * s;
    float r = x - roundEven(x);
    float near = clbl_bl_fract_near_tent(r, s);
    float g = clbl_bl_fract_g(clbl_bl_fract_exact(r + t)) - 2.0 * clbl_bl_fract_g(clbl_bl_fract_exact(r))
              + clbl_bl_fract_g(clbl_bl_fract_exact(r - t));
    float wide = 0.5 + g / (12.0 * t * t);
    return clbl_bl_pick(clbl_bl_fract_exact(x), t <= 1.0 ? near : wide, w);
}

#endif /* CLBL_BL_FRACT_GLSL */
