/* clbl band-limited primitive library: shared helpers.
 *
 * Include after the lane header (lanef/lanei typedefs) and lanemath.cl, before any bl_<fn>.cl.
 * Kernels are variance-matched to w: Gaussian sigma = w, box half-width sqrt(3) w,
 * tent half-width sqrt(6) w.  Every primitive returns f(x) exactly where w <= 1e-7 and
 * evaluates its blurred branch on a safe w there, so no lane divides by zero.
 * Formulas mirror clbl/bandlimit/primitives.py operation for operation. */
#ifndef CLBL_BL_COMMON_CL
#define CLBL_BL_COMMON_CL

#define CLBL_BL_TINY_W 1e-7f
#define CLBL_BL_SQRT3 1.7320508075688772f
#define CLBL_BL_SQRT6 2.449489742783178f
#define CLBL_BL_INV_SQRT_2PI 0.3989422804014327f

/* 5-point Gauss-Legendre nodes and weights on [0, 1] (wide Gaussian sat, smooth) */
__constant float clbl_bl_gl5_t[5] = {4.691007703e-02f, 2.307653449e-01f, 5.000000000e-01f,
                                     7.692346551e-01f, 9.530899230e-01f};
__constant float clbl_bl_gl5_c[5] = {1.184634425e-01f, 2.393143352e-01f, 2.844444444e-01f,
                                     2.393143352e-01f, 1.184634425e-01f};

/* w where w > 1e-7, else 1 (keeps the discarded branch finite) */
inline lanef clbl_bl_safe_w(lanef w)
{
    return select(w, (lanef)(1.0f), w <= CLBL_BL_TINY_W);
}

/* f(x) exactly where w <= 1e-7, the blurred value elsewhere */
inline lanef clbl_bl_pick(lanef exact, lanef blurred, lanef w)
{
    return select(blurred, exact, w <= CLBL_BL_TINY_W);
}

/* x^n, n >= 0 a small constant after inlining */
inline lanef clbl_bl_ipow(lanef x, int n)
{
    lanef p = (lanef)(1.0f);
    for (int i = 0; i < n; ++i)
        p *= x;
    return p;
}

/* E[(u - e)^j] for any zero-mean kernel of variance w^2, j <= 3 */
inline lanef clbl_bl_ramp_poly(lanef u, lanef w, int j)
{
    if (j == 0) return (lanef)(1.0f);
    if (j == 1) return u;
    if (j == 2) return u * u + w * w;
    return u * u * u + 3.0f * u * w * w;
}

/* R_j(u) = E[(u - e)+^j], e ~ N(0, w^2): partial moments of N(u, w^2) */
inline lanef clbl_bl_ramp_gauss(lanef u, lanef w, int j)
{
    lanef z = u / w;
    lanef e = exp(-0.5f * z * z);
    lanef P = clbl_phi_lanes(z, e);  /* lanemath.cl: one exp for the CDF and the density */
    lanef p = CLBL_BL_INV_SQRT_2PI * e;
    lanef w2 = w * w;
    if (j == 0) return P;
    if (j == 1) return u * P + w * p;
    if (j == 2) return (u * u + w2) * P + u * w * p;
    return (u * u * u + 3.0f * u * w2) * P + (u * u + 2.0f * w2) * w * p;
}

/* box: (u + a)^(j+1) / (2a(j+1)) inside |u| < a, 0 left, moments right */
inline lanef clbl_bl_ramp_box(lanef u, lanef w, int j)
{
    lanef a = CLBL_BL_SQRT3 * w;
    lanef inside = clbl_bl_ipow(u + a, j + 1) / ((2.0f * (float)(j + 1)) * a);
    lanef r = select(clbl_bl_ramp_poly(u, w, j), inside, u < a);
    return select(r, (lanef)(0.0f), u <= -a);
}

/* tent: [(u + T)^(j+2) - 2 u+^(j+2)] / ((j+1)(j+2) T^2) inside |u| < T */
inline lanef clbl_bl_ramp_tent(lanef u, lanef w, int j)
{
    lanef t = CLBL_BL_SQRT6 * w;
    lanef inside = (clbl_bl_ipow(u + t, j + 2) - 2.0f * clbl_bl_ipow(fmax(u, 0.0f), j + 2))
                   / (((float)((j + 1) * (j + 2))) * t * t);
    lanef r = select(clbl_bl_ramp_poly(u, w, j), inside, u < t);
    return select(r, (lanef)(0.0f), u <= -t);
}

/* f = 0 left of 0 and 1 right of 1: exact outside the support of half-width h */
inline lanef clbl_bl_clip01(lanef v, lanef x, lanef h)
{
    v = select(v, (lanef)(0.0f), x + h <= 0.0f);
    return select(v, (lanef)(1.0f), x - h >= 1.0f);
}

/* sin u / u (1 - u^2/6 near 0) */
inline lanef clbl_bl_sinc(lanef u)
{
    lanei small = fabs(u) < 1e-3f;
    lanef s = select(u, (lanef)(1.0f), small);
    return select(sin(s) / s, 1.0f - u * u * (1.0f / 6.0f), small);
}

/* sinh u / u (1 + u^2/6 near 0) */
inline lanef clbl_bl_sinhc(lanef u)
{
    lanei small = fabs(u) < 1e-3f;
    lanef s = select(u, (lanef)(1.0f), small);
    return select(sinh(s) / s, 1.0f + u * u * (1.0f / 6.0f), small);
}

#endif /* CLBL_BL_COMMON_CL */
