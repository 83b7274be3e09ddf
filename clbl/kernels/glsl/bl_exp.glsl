/* Band-limited exp x, GLSL; mirrors its OpenCL twin clbl/kernels/bl_exp.cl (needs
 * bl_common.glsl): exp x times the kernel's moment generating function E[e^e]:
 * Gaussian exp(x + w^2/2), box sinh(a)/a (a = sqrt3 w), tent (sinh(T/2) / (T/2))^2
 * (clbl_bl_sinhc: series for small arguments, see bl_common.glsl). */
#ifndef CLBL_BL_EXP_GLSL
#define CLBL_BL_EXP_GLSL

float clbl_bl_exp_gauss(float x, float w)
{
    return clbl_bl_pick(exp(x), exp(x + 0.5 * w * w), w);
}

float clbl_bl_exp_box(float x, float w)
{
    return clbl_bl_pick(exp(x), exp(x) * clbl_bl_sinhc(CLBL_BL_SQRT3 * w), w);
}

float clbl_bl_exp_tent(float x, float w)
{
    float k = clbl_bl_sinhc(0.5 * CLBL_BL_SQRT6 * w);
    return clbl_bl_pick(exp(x), exp(x) * (k * k), w);
}

#endif /* CLBL_BL_EXP_GLSL */
