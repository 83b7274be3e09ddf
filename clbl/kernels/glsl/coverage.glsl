/* The horizon for GL renders of band-limited shaders: scene.cl's depth strata
 * (see clbl_stratum there), term for term.  Needs scene.glsl and the device library's
 * clbl_erfc (clbl/library/common.py) before it. */
#ifndef CLBL_COVERAGE_GLSL
#define CLBL_COVERAGE_GLSL

#define CLBL_STRATA 6
const float clbl_stratum_bounds[CLBL_STRATA + 1] = float[](0.0, 0.125, 0.25, 0.5, 1.0, 2.0, 40.0);

float clbl_side() { return clbl_cam[25] < 0.0 ? 1.0 : -1.0; }

/* Signed depth of row y into the plane, in filter widths (a quadric fills the frame: it has
 * no horizon, and every row is deep inside). */
float clbl_horizon_depth(float y, float sigma_px)
{
    if (clbl_cam[26] != 0.0)
        return 1e30;
    return clbl_side() * (y - clbl_cam[24]) / sigma_px;
}

bool clbl_in_band(float u) { return u < 3.0 && u > -4.5; }

float clbl_stratum(float u, float sigma_px, int k, out float yk, out float sdk)
{
    float a = clbl_stratum_bounds[k] - u, b = clbl_stratum_bounds[k + 1] - u;
    float pa = 0.3989422804014327 * exp(-0.5 * a * a);
    float pb = 0.3989422804014327 * exp(-0.5 * b * b);
    float m = 0.5 * (clbl_erfc(a * 0.7071067811865476) - clbl_erfc(b * 0.7071067811865476));
    bool live = m > 1e-12;
    float mm = live ? m : 1.0;
    float mean = clamp((pa - pb) / mm, a, b);
    float var = 1.0 + (a * pa - b * pb) / mm - mean * mean;
    sdk = sqrt(clamp(var, 0.0, 1.0));
    yk = clbl_cam[24] + clbl_side() * max(sigma_px * (u + mean), 1e-3);
    return live ? m : 0.0;
}

#endif /* CLBL_COVERAGE_GLSL */
