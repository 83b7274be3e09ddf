/* Band-limited |x| (needs bl_common.cl): |t| = 2 t+ - t, so abs^ = 2 R_1(x) - x.
 * Gaussian: x erf(x / w sqrt2) + w sqrt(2/pi) exp(-x^2 / 2w^2); box: (x^2 + a^2) / 2a inside
 * |x| < a; tent: T (1 + 3u^2 - u^3) / 3 inside, u = |x| / T; |x| outside the support. */
#ifndef CLBL_BL_ABS_CL
#define CLBL_BL_ABS_CL

lanef clbl_bl_abs_gauss(lanef x, lanef w)
{
    return clbl_bl_pick(fabs(x), 2.0f * clbl_bl_ramp_gauss(x, clbl_bl_safe_w(w), 1) - x, w);
}

lanef clbl_bl_abs_box(lanef x, lanef w)
{
    return clbl_bl_pick(fabs(x), 2.0f * clbl_bl_ramp_box(x, clbl_bl_safe_w(w), 1) - x, w);
}

lanef clbl_bl_abs_tent(lanef x, lanef w)
{
    return clbl_bl_pick(fabs(x), 2.0f * clbl_bl_ramp_tent(x, clbl_bl_safe_w(w), 1) - x, w);
}

#endif /* CLBL_BL_ABS_CL */
