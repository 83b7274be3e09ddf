/* Band-limited clamp(x, 0, 1) (needs bl_common.cl).
 * clamp(t, 0, 1) = t+ - (t - 1)+ = (|t| - |t - 1| + 1) / 2 exactly, so sat^ = R_1(x) - R_1(x - 1)
 * (narrow kernels).  Wide kernels (half-width >= 1; Gaussian w >= 1) use forms that do not
 * cancel: Heckbert with F1 = {0, t^2/2, t - 1/2}, F2 = {0, t^3/6, t^2/2 - t/2 + 1/6} (box, tent)
 * and 5-point Gauss-Legendre of int_0^1 Phi((x - t)/w) dt (Gaussian, error < 5e-11). */
#ifndef CLBL_BL_SAT_CL
#define CLBL_BL_SAT_CL

inline lanef clbl_bl_sat_f1(lanef t)
{
    lanef v = select(0.5f * t * t, t - 0.5f, t > 1.0f);
    return select(v, (lanef)(0.0f), t < 0.0f);
}

inline lanef clbl_bl_sat_f2(lanef t)
{
    lanef v = select(t * t * t * (1.0f / 6.0f), 0.5f * t * t - 0.5f * t + (1.0f / 6.0f), t > 1.0f);
    return select(v, (lanef)(0.0f), t < 0.0f);
}

lanef clbl_bl_sat_gauss(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef narrow = clbl_bl_ramp_gauss(x, s, 1) - clbl_bl_ramp_gauss(x - 1.0f, s, 1);
    lanef wide = (lanef)(0.0f);
    for (int i = 0; i < 5; ++i)
        wide += clbl_bl_gl5_c[i] * clbl_bl_ramp_gauss(x - clbl_bl_gl5_t[i], s, 0);
    return clbl_bl_pick(clamp(x, 0.0f, 1.0f), select(narrow, wide, s >= 1.0f), w);
}

lanef clbl_bl_sat_box(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef a = CLBL_BL_SQRT3 * s;
    lanef narrow = clbl_bl_ramp_box(x, s, 1) - clbl_bl_ramp_box(x - 1.0f, s, 1);
    lanef wide = clbl_bl_clip01((clbl_bl_sat_f1(x + a) - clbl_bl_sat_f1(x - a)) / (2.0f * a), x, a);
    return clbl_bl_pick(clamp(x, 0.0f, 1.0f), select(narrow, wide, a >= 1.0f), w);
}

lanef clbl_bl_sat_tent(lanef x, lanef w)
{
    lanef s = clbl_bl_safe_w(w);
    lanef t = CLBL_BL_SQRT6 * s;
    lanef narrow = clbl_bl_ramp_tent(x, s, 1) - clbl_bl_ramp_tent(x - 1.0f, s, 1);
    lanef heck = (clbl_bl_sat_f2(x + t) - 2.0f * clbl_bl_sat_f2(x) + clbl_bl_sat_f2(x - t)) / (t * t);
    lanef wide = clbl_bl_clip01(heck, x, t);
    return clbl_bl_pick(clamp(x, 0.0f, 1.0f), select(narrow, wide, t >= 1.0f), w);
}

#endif /* CLBL_BL_SAT_CL */
