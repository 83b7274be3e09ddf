/* Band-limited clamp(x, 0, 1), GLSL; mirrors its OpenCL twin clbl/kernels/bl_sat.cl (needs
 * bl_common.glsl).
 * clamp(t, 0, 1) = t+ - (t - 1)+ = (|t| - |t - 1| + 1) / 2 exactly, so sat^ = R_1(x) - R_1(x - 1)
 * (narrow kernels).  Wide kernels (half-width >= 1; Gaussian w >= 1) use forms that do not
 * cancel: Heckbert with F1 = {0, t^2/2, t - 1/2}, F2 = {0, t^3/6, t^2/2 - t/2 + 1/6} (box, tent)
 * and 5-point Gauss-Legendre of int_0^1 Phi((x - t)/w) dt (Gaussian, error < 5e-11). */
#ifndef CLBL_BL_SAT_GLSL
#define CLBL_BL_SAT_GLSL

float clbl_bl_sat_f1(float t)
{
    float v = t > 1.0 ? t - 0.5 : 0.5 * t * t;
    return t < 0.0 ? 0.0 : v;
}

float clbl_bl_sat_f2(float t)
{
    float v = t > 1.0 ? 0.5 * t * t - 0.5 * t + (1.0 / 6.0) : t * t * t * (1.0 / 6.0);
    return t < 0.0 ? 0.0 : v;
}

float clbl_bl_sat_gauss(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float narrow = clbl_bl_ramp_gauss(x, s, 1) - clbl_bl_ramp_gauss(x - 1.0, s, 1);
    float wide = 0.0;
    for (int i = 0; i < 5; ++i)
        wide += clbl_bl_gl5_c[i] * clbl_bl_ramp_gauss(x - clbl_bl_gl5_t[i], s, 0);
    return clbl_bl_pick(clamp(x, 0.0, 1.0), s >= 1.0 ? wide : narrow, w);
}

float clbl_bl_sat_box(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float a = CLBL_BL_SQRT3 * s;
    float narrow = clbl_bl_ramp_box(x, s, 1) - clbl_bl_ramp_box(x - 1.0, s, 1);
    float wide = clbl_bl_clip01((clbl_bl_sat_f1(x + a) - clbl_bl_sat_f1(x - a)) / (2.0 * a), x, a);
    return clbl_bl_pick(clamp(x, 0.0, 1.0), a >= 1.0 ? wide : narrow, w);
}

float clbl_bl_sat_tent(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float t = CLBL_BL_SQRT6 * s;
    float narrow = clbl_bl_ramp_tent(x, s, 1) - clbl_bl_ramp_tent(x - 1.0, s, 1);
    float heck = (clbl_bl_sat_f2(x + t) - 2.0 * clbl_bl_sat_f2(x) + clbl_bl_sat_f2(x - t)) / (t * t);
    float wide = clbl_bl_clip01(heck, x, t);
    return clbl_bl_pick(clamp(x, 0.0, 1.0), t >= 1.0 ? wide : narrow, w);
}

#endif /* CLBL_BL_SAT_GLSL */
