/* Band-limited Heaviside H(x) = (x >= 0), GLSL; mirrors its OpenCL twin
 * clbl/kernels/bl_step0.cl (needs bl_common.glsl): the kernel's CDF R_0(x).
 * Gaussian (1 + erf(x / w sqrt2)) / 2; box clamp((x + a) / 2a, 0, 1); tent piecewise quadratic.
 * GLSL step(e, x) is step0(x - e). */
#ifndef CLBL_BL_STEP0_GLSL
#define CLBL_BL_STEP0_GLSL

float clbl_bl_heaviside(float x)
{
    return x < 0.0 ? 0.0 : 1.0;
}

float clbl_bl_step0_gauss(float x, float w)
{
    return clbl_bl_pick(clbl_bl_heaviside(x), clbl_bl_ramp_gauss(x, clbl_bl_safe_w(w), 0), w);
}

float clbl_bl_step0_box(float x, float w)
{
    return clbl_bl_pick(clbl_bl_heaviside(x), clbl_bl_ramp_box(x, clbl_bl_safe_w(w), 0), w);
}

float clbl_bl_step0_tent(float x, float w)
{
    return clbl_bl_pick(clbl_bl_heaviside(x), clbl_bl_ramp_tent(x, clbl_bl_safe_w(w), 0), w);
}

#endif /* CLBL_BL_STEP0_GLSL */
