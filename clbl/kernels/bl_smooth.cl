/* Band-limited smoothstep s(t) = 3t^2 - 2t^3 on [0, 1], 0 left, 1 right (needs bl_common.cl).
 * s = 3t+^2 - 2t+^3 + 3(t-1)+^2 + 2(t-1)+^3, so narrow kernels use the same combination of the
 * ramps R_2, R_3 (exact; the Gaussian one is the truncated-Gaussian-moment closed form).  Wide
 * kernels (half-width >= 1; Gaussian w >= 1) avoid its cancellation: Heckbert with
 * S1 = {0, t^3 - t^4/2, t - 1/2}, S2 = {0, t^4/4 - t^5/10, t^2/2 - t/2 + 3/20} (box, tent), and
 * 5-point Gauss-Legendre of int_0^1 6t(1-t) Phi((x - t)/w) dt (Gaussian, error < 3e-9). */
#ifndef CLBL_BL_SMOOTH_CL
#define CLBL_BL_SMOOTH_CL

/* Gauss-Legendre weights on [0, 1] times s'(t) = 6t(1 - t) */
__constant float clbl_bl_gl5_s[5] = {3.177866313e-02f, 2.548880035e-01f, 4.266666667e-01f,
                                     2.548880035e-01f, 3.177866313e-02f};

inline lanef clbl_bl_smooth_exact(lanef x)
{
    lanef c = clamp(x, 0.0f, 1.0f);
    return c * c * (3.0f - 2.0f * c);
}

inline lanef clbl_bl_smooth_s1(lanef t)
{
    lanef v = select(t * t * t - 0.5f * t * t * t * t, t - 0.5f, t > 1.0f);
    return select(v, (lanef)(0.0f), t < 0.0f);
}

inline lanef clbl_bl_smooth_s2(lanef t)
{
    lanef t2 = t * t;
    lanef v = select(0.25f * t2 * t2 - 0.1f * t2 * t2 * t, 0.5f * t2 - 0.5f * t + 0.15f, t > 1.0f);
    return select(v, (lanef)(0.0f), t < 0.0f);
}

#define CLBL_BL_SMOOTH_RAMPS(R, y, s) \
    (3.0f * R(y, s, 2) - 2.0f * R(y, s, 3) + 3.0f * R((y) - 1.0f, s, 2) + 2.0f * R((y) - 1.0f, s, 3))
/* s(t) = 1 - s(1 - t): evaluate the ramps at y = min(x, 1 - x), where they stay small */
#define CLBL_BL_SMOOTH_NARROW(R, x, s) \
    select(CLBL_BL_SMOOTH_RAMPS(R, x, s), 1.0f - CLBL_BL_SMOOTH_RAMPS(R, 1.0f - (x), s), (x) > 0.5f)

lanef clbl_bl_smooth_gauss(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef narrow = CLBL_BL_SMOOTH_NARROW(clbl_bl_ramp_gauss, x, s);
    lanef wide = (lanef)(0.0f);
    for (int i = 0; i < 5; ++i)
        wide += clbl_bl_gl5_s[i] * clbl_bl_ramp_gauss(x - clbl_bl_gl5_t[i], s, 0);
    return clbl_bl_pick(clbl_bl_smooth_exact(x), select(narrow, wide, s >= 1.0f), w);
}

lanef clbl_bl_smooth_box(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef a = CLBL_BL_SQRT3 * s;
    lanef narrow = CLBL_BL_SMOOTH_NARROW(clbl_bl_ramp_box, x, s);
    lanef heck = (clbl_bl_smooth_s1(x + a) - clbl_bl_smooth_s1(x - a)) / (2.0f * a);
    lanef wide = clbl_bl_clip01(heck, x, a);
    return clbl_bl_pick(clbl_bl_smooth_exact(x), select(narrow, wide, a >= 1.0f), w);
}

lanef clbl_bl_smooth_tent(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef t = CLBL_BL_SQRT6 * s;
    lanef narrow = CLBL_BL_SMOOTH_NARROW(clbl_bl_ramp_tent, x, s);
    lanef heck = (clbl_bl_smooth_s2(x + t) - 2.0f * clbl_bl_smooth_s2(x) + clbl_bl_smooth_s2(x - t))
                 / (t * t);
    lanef wide = clbl_bl_clip01(heck, x, t);
    return clbl_bl_pick(clbl_bl_smooth_exact(x), select(narrow, wide, t >= 1.0f), w);
}

#endif /* CLBL_BL_SMOOTH_CL */
