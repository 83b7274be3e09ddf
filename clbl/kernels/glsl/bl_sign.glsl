/* Band-limited sign x, GLSL; mirrors its OpenCL twin clbl/kernels/bl_sign.cl (needs
 * bl_common.glsl): sign t = 2H(t) - 1, so sign^ = 2 R_0(x) - 1.
 * Gaussian erf(x / w sqrt2); box clamp(x / a, -1, 1); tent sign(x)(2u - u^2), u = min(|x|/T, 1). */
#ifndef CLBL_BL_SIGN_GLSL
#define CLBL_BL_SIGN_GLSL

float clbl_bl_sign_gauss(float x, float w)
{
    return clbl_bl_pick(sign(x), 2.0 * clbl_bl_ramp_gauss(x, clbl_bl_safe_w(w), 0) - 1.0, w);
}

float clbl_bl_sign_box(float x, float w)
{
    return clbl_bl_pick(sign(x), 2.0 * clbl_bl_ramp_box(x, clbl_bl_safe_w(w), 0) - 1.0, w);
}

float clbl_bl_sign_tent(float x, float w)
{
    return clbl_bl_pick(sign(x), 2.0 * clbl_bl_ramp_tent(x, clbl_bl_safe_w(w), 0) - 1.0, w);
}

#endif /* CLBL_BL_SIGN_GLSL */
