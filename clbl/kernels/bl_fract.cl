/* Band-limited fract x = x - floor(x) (needs bl_common.cl).  fract^ is 1-periodic, so x is
 * reduced to r = x - rint(x) in [-1/2, 1/2] first (exact in floating point; the jump sits at
 * r = 0, so float32 depends on |x| only through the rounding of x itself).
 *   near: fract^ = r + P(e > r) + P(e > 1 + r) - P(e > 1 - r)
 *         (floor^ = n - 2 + sum CDF(r - k), k in {-1, 0, 1}), exact for box/tent with
 *         half-width <= 1.5, used up to 1;
 *   wide box:  1/2 + [h(fract(r + a)) - h(fract(r - a))] / 4a,                 h(f) = f(f - 1);
 *   wide tent: 1/2 + [g(fract(r + T)) - 2g(fract r) + g(fract(r - T))] / 12T^2, g(f) = f(2f-1)(f-1)
 *         (Heckbert's F1, F2 with their polynomial parts differenced exactly);
 *   Gaussian: the near form below w = 0.25 (drops integers beyond n +- 1: error <= 1e-9),
 *         1/2 - sum_{n=1..3} exp(-2 pi^2 n^2 w^2) sin(2 pi n r) / (pi n) above (error <= 2.1e-10).
 * See clbl/bandlimit/primitives.py: fract_blur for the measurements behind the switch. */
#ifndef CLBL_BL_FRACT_CL
#define CLBL_BL_FRACT_CL

#define CLBL_BL_FRACT_SWITCH_W 0.25f

inline lanef clbl_bl_fract_exact(lanef x)
{
    return x - floor(x);
}

/* P(e > u) = R_0(-u) for the three integers around x */
#define CLBL_BL_FRACT_NEAR(R, r, s) \
    ((r) + R(-(r), s, 0) + R(-1.0f - (r), s, 0) - R((r) - 1.0f, s, 0))

lanef clbl_bl_fract_gauss(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef r = x - rint(x);
    lanef near = CLBL_BL_FRACT_NEAR(clbl_bl_ramp_gauss, r, s);
    lanef q = -2.0f * M_PI_F * M_PI_F * s * s;
    lanef series = (lanef)(0.5f);
    for (int n = 1; n <= 3; ++n)
        series -= exp(q * (float)(n * n)) * sinpi((2.0f * n) * r) * (M_1_PI_F / n);
    return clbl_bl_pick(clbl_bl_fract_exact(x), select(series, near, s < CLBL_BL_FRACT_SWITCH_W), w);
}

lanef clbl_bl_fract_box(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef a = CLBL_BL_SQRT3 * s;
    lanef r = x - rint(x);
    lanef near = CLBL_BL_FRACT_NEAR(clbl_bl_ramp_box, r, s);
    lanef fp = clbl_bl_fract_exact(r + a), fm = clbl_bl_fract_exact(r - a);
    lanef wide = 0.5f + (fp * (fp - 1.0f) - fm * (fm - 1.0f)) / (4.0f * a);
    return clbl_bl_pick(clbl_bl_fract_exact(x), select(wide, near, a <= 1.0f), w);
}

inline lanef clbl_bl_fract_g(lanef f)
{
    return f * (2.0f * f - 1.0f) * (f - 1.0f);
}

lanef clbl_bl_fract_tent(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef t = CLBL_BL_SQRT6 * s;
    lanef r = x - rint(x);
    lanef near = CLBL_BL_FRACT_NEAR(clbl_bl_ramp_tent, r, s);
    lanef g = clbl_bl_fract_g(clbl_bl_fract_exact(r + t)) - 2.0f * clbl_bl_fract_g(clbl_bl_fract_exact(r))
              + clbl_bl_fract_g(clbl_bl_fract_exact(r - t));
    lanef wide = 0.5f + g / (12.0f * t * t);
    return clbl_bl_pick(clbl_bl_fract_exact(x), select(wide, near, t <= 1.0f), w);
}

#endif /* CLBL_BL_FRACT_CL */
