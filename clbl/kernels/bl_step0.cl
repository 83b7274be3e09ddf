/* Band-limited Heaviside H(x) = (x >= 0) (needs bl_common.cl): the kernel's CDF R_0(x).
 * Gaussian (1 + erf(x / w sqrt2)) / 2; box clamp((x + a) / 2a, 0, 1); tent piecewise quadratic.
 * GLSL step(e, x) is step0(x - e). */
#ifndef CLBL_BL_STEP0_CL
#define CLBL_BL_STEP0_CL

inline lanef clbl_bl_heaviside(lanef x)
{
    return select((lanef)(1.0f), (lanef)(0.0f), x < 0.0f);
}

lanef clbl_bl_step0_gauss(lanef x, lanef w)
{
    return clbl_bl_pick(clbl_bl_heaviside(x), clbl_bl_ramp_gauss(x, clbl_bl_safe_w(w), 0), w);
}

lanef clbl_bl_step0_box(lanef x, lanef w)
{
    return clbl_bl_pick(clbl_bl_heaviside(x), clbl_bl_ramp_box(x, clbl_bl_safe_w(w), 0), w);
}

lanef clbl_bl_step0_tent(lanef x, lanef w)
{
    return clbl_bl_pick(clbl_bl_heaviside(x), clbl_bl_ramp_tent(x, clbl_bl_safe_w(w), 0), w);
}

#endif /* CLBL_BL_STEP0_CL */
