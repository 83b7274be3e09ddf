/* The horizon for GL renders of band-limited shaders: scene.cl's depth strata
 * (see clbl_stratum there), term for term.  Needs scene.glsl and the device library's
 * clbl_erfc (clbl/library/common.py) before it. */
#ifndef CLBL_COVERAGE_GLSL
#define CLBL_COVERAGE_GLSL

/* (CLBL_STRATA, CLBL_STRATUM_BOUNDS and CLBL_BAND_*: clbl/scene/header.py) */

float clbl_side() { return clbl_cam[CLBL_CAM_DZDY] < 0.0 ? 1.0 : -1.0; }

/* Signed depth of row y into the plane, in filter widths (a quadric fills the frame: it has
 * no horizon, and every row is deep inside). */
float clbl_horizon_depth(float y, float sigma_px)
{
    if (clbl_cam[CLBL_CAM_GEOMETRY] != float(CLBL_GEO_PLANE))
        return 1e30;
    return clbl_side() * (y - clbl_cam[CLBL_CAM_HORIZON]) / sigma_px;
}

bool clbl_in_band(float u) { return u < CLBL_BAND_BELOW && u > -CLBL_BAND_ABOVE; }

float clbl_stratum(float u, float sigma_px, int k, out float yk, out float sdk)
{
    float a = CLBL_STRATUM_BOUNDS[k] - u, b = CLBL_STRATUM_BOUNDS[k + 1] - u;
    float pa = 0.3989422804014327 * exp(-0.5 * a * a);
    float pb = 0.3989422804014327 * exp(-0.5 * b * b);
    float m = 0.5 * (clbl_erfc(a * 0.7071067811865476) - clbl_erfc(b * 0.7071067811865476));
    bool live = m > 1e-12;
    float mm = live ? m : 1.0;
    float mean = clamp((pa - pb) / mm, a, b);
    float var = 1.0 + (a * pa - b * pb) / mm - mean * mean;
    sdk = sqrt(clamp(var, 0.0, 1.0));
    yk = clbl_cam[CLBL_CAM_HORIZON] + clbl_side() * max(sigma_px * (u + mean), 1e-3);
    return live ? m : 0.0;
}

#endif /* CLBL_COVERAGE_GLSL */
