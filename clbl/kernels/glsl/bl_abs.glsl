/* Band-limited |x|, GLSL; mirrors its OpenCL twin clbl/kernels/bl_abs.cl (needs
 * bl_common.glsl): |t| = 2 t+ - t, so abs^ = 2 R_1(x) - x.
 * Gaussian: x erf(x / w sqrt2) + w sqrt(2/pi) exp(-x^2 / 2w^2); box: (x^2 + a^2) / 2a inside
 * |x| < a; tent: T (1 + 3u^2 - u^3) / 3 inside, u = |x| / T; |x| outside the support. */
#ifndef CLBL_BL_ABS_GLSL
#define CLBL_BL_ABS_GLSL

float clbl_bl_abs_gauss(float x, float w)
{
    return clbl_bl_pick(abs(x), 2.0 * clbl_bl_ramp_gauss(x, clbl_bl_safe_w(w), 1) - x, w);
}

float clbl_bl_abs_box(float x, float w)
{
    return clbl_bl_pick(abs(x), 2.0 * clbl_bl_ramp_box(x, clbl_bl_safe_w(w), 1) - x, w);
}

float clbl_bl_abs_tent(float x, float w)
{
    return clbl_bl_pick(abs(x), 2.0 * clbl_bl_ramp_tent(x, clbl_bl_safe_w(w), 1) - x, w);
}

#endif /* CLBL_BL_ABS_GLSL */
