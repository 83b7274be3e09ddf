/* Band-limited sign x (needs bl_common.cl): sign t = 2H(t) - 1, so sign^ = 2 R_0(x) - 1.
 * Gaussian erf(x / w sqrt2); box clamp(x / a, -1, 1); tent sign(x)(2u - u^2), u = min(|x|/T, 1). */
#ifndef CLBL_BL_SIGN_CL
#define CLBL_BL_SIGN_CL

lanef clbl_bl_sign_gauss(lanef x, lanef w)
{
    return clbl_bl_pick(sign(x), 2.0f * clbl_bl_ramp_gauss(x, clbl_bl_safe_w(w), 0) - 1.0f, w);
}

lanef clbl_bl_sign_box(lanef x, lanef w)
{
    return clbl_bl_pick(sign(x), 2.0f * clbl_bl_ramp_box(x, clbl_bl_safe_w(w), 0) - 1.0f, w);
}

lanef clbl_bl_sign_tent(lanef x, lanef w)
{
    return clbl_bl_pick(sign(x), 2.0f * clbl_bl_ramp_tent(x, clbl_bl_safe_w(w), 0) - 1.0f, w);
}

#endif /* CLBL_BL_SIGN_CL */
