/* Band-limited smoothstep s(t) = 3t^2 - 2t^3 on [0, 1], 0 left, 1 right, GLSL; mirrors its
 * OpenCL twin clbl/kernels/bl_smooth.cl (needs bl_common.glsl).
 * s = 3t+^2 - 2t+^3 + 3(t-1)+^2 + 2(t-1)+^3, so narrow kernels use the same combination of the
 * ramps R_2, R_3 (exact; the Gaussian one is the truncated-Gaussian-moment closed form).  Wide
 * kernels (half-width >= 1; Gaussian w >= 1) avoid its cancellation: Heckbert with
 * S1 = {0, t^3 - t^4/2, t - 1/2}, S2 = {0, t^4/4 - t^5/10, t^2/2 - t/2 + 3/20} (box, tent), and
 * 5-point Gauss-Legendre of int_0^1 6t(1-t) Phi((x - t)/w) dt (Gaussian, error < 3e-9).
 * The OpenCL macros CLBL_BL_SMOOTH_RAMPS/NARROW are one function per kernel here. */
#ifndef CLBL_BL_SMOOTH_GLSL
#define CLBL_BL_SMOOTH_GLSL

/* Gauss-Legendre weights on [0, 1] times s'(t) = 6t(1 - t) */
const float clbl_bl_gl5_s[5] = float[5](3.177866313e-02, 2.548880035e-01, 4.266666667e-01,
                                        2.548880035e-01, 3.177866313e-02);

float clbl_bl_smooth_exact(float x)
{
    float c = clamp(x, 0.0, 1.0);
    return c * c * (3.0 - 2.0 * c);
}

float clbl_bl_smooth_s1(float t)
{
    float v = t > 1.0 ? t - 0.5 : t * t * t - 0.5 * t * t * t * t;
    return t < 0.0 ? 0.0 : v;
}

float clbl_bl_smooth_s2(float t)
{
    float t2 = t * t;
    float v = t > 1.0 ? 0.5 * t2 - 0.5 * t + 0.15 : 0.25 * t2 * t2 - 0.1 * t2 * t2 * t;
    return t < 0.0 ? 0.0 : v;
}

/* 3 R_2(y) - 2 R_3(y) + 3 R_2(y - 1) + 2 R_3(y - 1); s(t) = 1 - s(1 - t): the narrow form
 * evaluates it at y = min(x, 1 - x), where the ramps stay small */
float clbl_bl_smooth_ramps_gauss(float y, float s)
{
    return 3.0 * clbl_bl_ramp_gauss(y, s, 2) - 2.0 * clbl_bl_ramp_gauss(y, s, 3)
           + 3.0 * clbl_bl_ramp_gauss(y - 1.0, s, 2) + 2.0 * clbl_bl_ramp_gauss(y - 1.0, s, 3);
}

float clbl_bl_smooth_ramps_box(float y, float s)
{
    return 3.0 * clbl_bl_ramp_box(y, s, 2) - 2.0 * clbl_bl_ramp_box(y, s, 3)
           + 3.0 * clbl_bl_ramp_box(y - 1.0, s, 2) + 2.0 * clbl_bl_ramp_box(y - 1.0, s, 3);
}

float clbl_bl_smooth_ramps_tent(float y, float s)
{
    return 3.0 * clbl_bl_ramp_tent(y, s, 2) - 2.0 * clbl_bl_ramp_tent(y, s, 3)
           + 3.0 * clbl_bl_ramp_tent(y - 1.0, s, 2) + 2.0 * clbl_bl_ramp_tent(y - 1.0, s, 3);
}

float clbl_bl_smooth_gauss(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float narrow = x > 0.5 ? 1.0 - clbl_bl_smooth_ramps_gauss(1.0 - x, s)
                           : clbl_bl_smooth_ramps_gauss(x, s);
    float wide = 0.0;
    for (int i = 0; i < 5; ++i)
        wide += clbl_bl_gl5_s[i] * clbl_bl_ramp_gauss(x - clbl_bl_gl5_t[i], s, 0);
    return clbl_bl_pick(clbl_bl_smooth_exact(x), s >= 1.0 ? wide : narrow, w);
}

float clbl_bl_smooth_box(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float a = CLBL_BL_SQRT3 * s;
    float narrow = x > 0.5 ? 1.0 - clbl_bl_smooth_ramps_box(1.0 - x, s)
                           : clbl_bl_smooth_ramps_box(x, s);
    float heck = (clbl_bl_smooth_s1(x + a) - clbl_bl_smooth_s1(x - a)) / (2.0 * a);
    float wide = clbl_bl_clip01(heck, x, a);
    return clbl_bl_pick(clbl_bl_smooth_exact(x), a >= 1.0 ? wide : narrow, w);
}

float clbl_bl_smooth_tent(float x, float w)
{
    float s = clbl_bl_safe_w(w);
    float t = CLBL_BL_SQRT6 * s;
    float narrow = x > 0.5 ? 1.0 - clbl_bl_smooth_ramps_tent(1.0 - x, s)
                           : clbl_bl_smooth_ramps_tent(x, s);
    float heck = (clbl_bl_smooth_s2(x + t) - 2.0 * clbl_bl_smooth_s2(x) + clbl_bl_smooth_s2(x - t))
                 / (t * t);
    float wide = clbl_bl_clip01(heck, x, t);
    return clbl_bl_pick(clbl_bl_smooth_exact(x), t >= 1.0 ? wide : narrow, w);
}

#endif /* CLBL_BL_SMOOTH_GLSL */
