/* Band-limited sin x, GLSL; mirrors its OpenCL twin clbl/kernels/bl_sin.cl (needs
 * bl_common.glsl): sin x times the kernel's characteristic function at frequency 1:
 * Gaussian exp(-w^2/2), box sinc(a) (a = sqrt3 w = W/2), tent sinc(T/2)^2. */
#ifndef CLBL_BL_SIN_GLSL
#define CLBL_BL_SIN_GLSL

float clbl_bl_sin_gauss(float x, float w)
{
    return clbl_bl_pick(sin(x), sin(x) * exp(-0.5 * w * w), w);
}

float clbl_bl_sin_box(float x, float w)
{
    return clbl_bl_pick(sin(x), sin(x) * clbl_bl_sinc(CLBL_BL_SQRT3 * w), w);
}

float clbl_bl_sin_tent(float x, float w)
{
    float k = clbl_bl_sinc(0.5 * CLBL_BL_SQRT6 * w);
    return clbl_bl_pick(sin(x), sin(x) * (k * k), w);
}

#endif /* CLBL_BL_SIN_GLSL */
