/* Scene on OpenCL lanes: ground plane z = 0, or a sphere or hyperboloid filling the frame
 * (docs/geometry.md), under a pinhole camera, the
 * per-pixel texture footprint, and the per-pixel sample hash.
 *
 * Mirrors clbl/scene/camera.py and clbl/scene/sampling.py; the numpy code is
 * the reference and the tests hold the two together. The including harness
 * defines CLBL_LANES and the lane types lanef / lanei first, and includes lanemath.cl
 * (the coverage strata's Gaussian CDF); nothing here may name a fixed vector width,
 * so the lane count can change.
 *
 * cam is camera_params(): see its docstring for the layout (the CLBL_CAM_* slots).
 */
#ifndef CLBL_SCENE_CL
#define CLBL_SCENE_CL

/* CLBL_CAM_*, CLBL_GEO_*, CLBL_STRATA, CLBL_BAND_* and CLBL_STRATUM_BOUNDS come before this file
 * (clbl/scene/header.py: declared once, for OpenCL and GLSL alike). */

/* Smallest u1 fed to log in Box-Muller: 2^-24, the sample lattice spacing. */
#define CLBL_U_TINY 5.9604644775390625e-08f

/* Ray D = F + a R + b U through continuous pixel coordinates (x, y).
 * D.z is formed as (y - y_horizon) dD.z/dy instead: F.z + b U.z cancels to
 * nothing near the horizon, and float32 would lose most digits of 1/D.z. */
void clbl_ray(__global const float *cam, lanef x, lanef y, lanef d[3])
{
    lanef a = (x - 0.5f * cam[CLBL_CAM_W]) * cam[CLBL_CAM_K];
    lanef b = (0.5f * cam[CLBL_CAM_H] - y) * cam[CLBL_CAM_K];
    for (int c = 0; c < 2; ++c)
        d[c] = cam[CLBL_CAM_F + c] + a * cam[CLBL_CAM_R + c] + b * cam[CLBL_CAM_U + c];
    d[2] = (y - cam[CLBL_CAM_HORIZON]) * cam[CLBL_CAM_DZDY];
}

/* Hit mask (-1 where D.z < 0) and a D.z safe to divide by (-1 on misses),
 * so that misses flow through the arithmetic as finite values. */
lanei clbl_hit(lanef dz, lanef *safe_dz)
{
    lanei hit = isless(dz, (lanef)(0.0f));
    *safe_dz = select((lanef)(-1.0f), dz, hit);
    return hit;
}

/* Plane offsets (world xy) to texture space: scale * Rot(rotation) * p. */
void clbl_to_uv(__global const float *cam, lanef px, lanef py, lanef *s, lanef *t)
{
    float sc = cam[CLBL_CAM_SCALE];
    float co = cam[CLBL_CAM_COS], si = cam[CLBL_CAM_SIN];
    *s = sc * (co * px - si * py);
    *t = sc * (si * px + co * py);
}

/* The view's surface, a scalar per launch's camera: one branch for every lane. */
int clbl_geometry(__global const float *cam)
{
    return (int)cam[CLBL_CAM_GEOMETRY];
}

/* Ray D against the view's quadric q(P') = m0 x'^2 + y'^2 + z'^2 = r^2 (camera.py
 * _intersect): hit mask, ray parameter tr (0 on misses) and the local point
 * P' = O + tr D with O = C - centre.  The near root is c0 / (s - b), stable for
 * every sign of a, with a = q(D), b = D.M O, s = sqrt(b^2 - a c0). */
lanei clbl_quadric_hit(__global const float *cam, const lanef d[3], lanef *tr, lanef p[3])
{
    float m0 = clbl_geometry(cam) == CLBL_GEO_SPHERE ? 1.0f : -1.0f;
    float o[3], c0 = cam[CLBL_CAM_C0];
    for (int c = 0; c < 3; ++c)
        o[c] = cam[CLBL_CAM_POS + c] - cam[CLBL_CAM_CENTRE + c];
    lanef a = m0 * d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    lanef b = m0 * o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
    lanef disc = b * b - a * c0;
    lanef den = sqrt(fmax(disc, 0.0f)) - b;
    lanei h = isgreaterequal(disc, (lanef)(0.0f)) & isgreater(den, (lanef)(0.0f));
    *tr = select((lanef)(0.0f), c0 / select((lanef)(1.0f), den, h), h);
    for (int c = 0; c < 3; ++c)
        p[c] = o[c] + *tr * d[c];
    return h;
}

/* The quadric's chart (u0, v0) at local points p and the gradients of u0 and v0 in P
 * (camera.py _chart): v0 is the angle about the axis R = x from -F towards U, u0 the
 * latitude towards R (sphere) or the position along it (hyperboloid), in arc length at the
 * radius. */
void clbl_quadric_chart(__global const float *cam, const lanef p[3], lanef *u0, lanef *v0,
                        lanef gu[3], lanef gv[3])
{
    float r = cam[CLBL_CAM_RADIUS];
    __global const float *f = cam + CLBL_CAM_F, *u = cam + CLBL_CAM_U;
    lanef a = p[0] * u[0] + p[1] * u[1] + p[2] * u[2];
    lanef b = -(p[0] * f[0] + p[1] * f[1] + p[2] * f[2]);
    lanef rho2 = fmax(a * a + b * b, 1e-30f);
    lanef over = r / rho2;
    *v0 = r * atan2(a, b);
    for (int c = 0; c < 3; ++c)
        gv[c] = (b * u[c] + a * f[c]) * over;
    if (clbl_geometry(cam) == CLBL_GEO_HYPERBOLOID) {
        *u0 = p[0];
        gu[0] = (lanef)(1.0f);
        gu[1] = gu[2] = (lanef)(0.0f);
        return;
    }
    lanef rho = sqrt(rho2), x = p[0];
    lanef w = r / (rho2 + x * x);
    *u0 = r * atan2(x, rho);
    gu[0] = rho * w;
    gu[1] = -x / rho * p[1] * w;
    gu[2] = -x / rho * p[2] * w;
}

/* Shading inputs at (x, y) on a quadric (clbl_scene's other half). */
void clbl_scene_quadric(__global const float *cam, const lanef d[3], lanef *s, lanef *t,
                        lanef *pos, lanef *nrm, lanef *view, lanef *light, lanef *time,
                        lanei *hit)
{
    lanef tr, p[3], u0, v0, gu[3], gv[3], zero = (lanef)(0.0f);
    lanei h = clbl_quadric_hit(cam, d, &tr, p);
    clbl_quadric_chart(cam, p, &u0, &v0, gu, gv);
    lanef su, tu;
    clbl_to_uv(cam, u0, v0, &su, &tu);
    *s = select(zero, su + cam[CLBL_CAM_OFFSET + 0], h);
    *t = select(zero, tu + cam[CLBL_CAM_OFFSET + 1], h);
    float m0 = clbl_geometry(cam) == CLBL_GEO_SPHERE ? 1.0f : -1.0f;
    lanef inv_n = rsqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);  /* |M P'| = |P'| */
    lanef inv_len = rsqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int c = 0; c < 3; ++c) {
        pos[c] = select(zero, cam[CLBL_CAM_CENTRE + c] + p[c], h);
        nrm[c] = select(zero, (c == 0 ? m0 : 1.0f) * p[c] * inv_n, h);
        view[c] = select(zero, -d[c] * inv_len, h);
        light[c] = (lanef)(cam[CLBL_CAM_LIGHT + c]);
    }
    *time = (lanef)(cam[CLBL_CAM_TIME]);
    *hit = h;
}

/* Shading inputs at (x, y). Misses get zeros for uv, position, normal and
 * view; light and time are scene constants and are set everywhere. */
void clbl_scene(__global const float *cam, lanef x, lanef y,
                lanef *s, lanef *t, lanef *pos, lanef *nrm,
                lanef *view, lanef *light, lanef *time, lanei *hit)
{
    lanef d[3], safe_dz;
    clbl_ray(cam, x, y, d);
    if (clbl_geometry(cam) != CLBL_GEO_PLANE) {
        clbl_scene_quadric(cam, d, s, t, pos, nrm, view, light, time, hit);
        return;
    }
    lanei h = clbl_hit(d[2], &safe_dz);
    lanef zero = (lanef)(0.0f);
    lanef tr = select(zero, -cam[CLBL_CAM_POS + 2] / safe_dz, h);
    lanef px = select(zero, cam[CLBL_CAM_POS + 0] + tr * d[0], h);
    lanef py = select(zero, cam[CLBL_CAM_POS + 1] + tr * d[1], h);
    lanef su, tu;
    clbl_to_uv(cam, px, py, &su, &tu);
    *s = select(zero, su + cam[CLBL_CAM_OFFSET + 0], h);
    *t = select(zero, tu + cam[CLBL_CAM_OFFSET + 1], h);
    pos[0] = px;
    pos[1] = py;
    pos[2] = zero;  /* on the plane exactly, as in numpy */
    nrm[0] = zero;
    nrm[1] = zero;
    nrm[2] = select(zero, (lanef)(1.0f), h);
    /* P = C + tD with t > 0, so the direction back to the camera is -D/|D|. */
    lanef inv_len = rsqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int c = 0; c < 3; ++c) {
        view[c] = select(zero, -d[c] * inv_len, h);
        light[c] = (lanef)(cam[CLBL_CAM_LIGHT + c]);
    }
    *time = (lanef)(cam[CLBL_CAM_TIME]);
    *hit = h;
}

/* The footprint from the Jacobian's rows (js, jt) = d(s,t)/d(x,y), the filter's y extent
 * scaled by ky: l1 == 0 gives docs/method.md's diagonal sigma_px * |row|_2 and the
 * covariance's cross term sigma_px^2 js . jt (sig[2]), l1 != 0 the paper's |row|_1 (and no
 * cross term).  sig: (sigma_s, sigma_t, Sigma_st). */
void clbl_footprint_rows(const lanef js[2], const lanef jt[2], float sigma_px, lanef ky,
                         int l1, lanei h, lanef *sig)
{
    lanef ws, wt, cross = (lanef)(0.0f);
    if (l1) {
        ws = fabs(js[0]) + ky * fabs(js[1]);
        wt = fabs(jt[0]) + ky * fabs(jt[1]);
    } else {
        /* sqrt of the sum of squares, not hypot: PoCL's hypot on float16 lanes costs five
         * times as much (2.1 vs 0.4 ns a call, the footprint's largest cost); an overflowing
         * square (|J| > 1.8e19, at the horizon) caps at FLT_MAX, a finite, huge width */
        lanef ys = ky * js[1], yt = ky * jt[1];
        ws = sigma_px * sqrt(fmin(js[0] * js[0] + ys * ys, FLT_MAX));
        wt = sigma_px * sqrt(fmin(jt[0] * jt[0] + yt * yt, FLT_MAX));
        cross = clamp(sigma_px * sigma_px * (js[0] * jt[0] + ys * yt), -FLT_MAX, FLT_MAX);
    }
    sig[0] = select((lanef)(0.0f), ws, h);
    sig[1] = select((lanef)(0.0f), wt, h);
    sig[2] = select((lanef)(0.0f), cross, h);
}

/* The footprint on a quadric: dt/dq = -t (grad q . dD/dq) / (grad q . D), dP/dq =
 * dt/dq D + t dD/dq, then the chart's gradients and the texture mapping. */
void clbl_footprint_quadric(__global const float *cam, const lanef d[3], float sigma_px,
                            lanef ky, int l1, lanef *sig)
{
    lanef tr, p[3], u0, v0, gu[3], gv[3];
    lanei h = clbl_quadric_hit(cam, d, &tr, p);
    clbl_quadric_chart(cam, p, &u0, &v0, gu, gv);
    float m0 = clbl_geometry(cam) == CLBL_GEO_SPHERE ? 1.0f : -1.0f, k = cam[CLBL_CAM_K];
    lanef g[3] = {m0 * p[0], p[1], p[2]};
    lanef along = g[0] * d[0] + g[1] * d[1] + g[2] * d[2];
    lanef scale = -tr / select((lanef)(-1.0f), along, h);
    lanef js[2], jt[2];
    for (int q = 0; q < 2; ++q) {
        int base = q == 0 ? CLBL_CAM_R : CLBL_CAM_U;
        float sgn = q == 0 ? k : -k;
        float dd[3] = {sgn * cam[base], sgn * cam[base + 1], sgn * cam[base + 2]};
        lanef dtr = scale * (g[0] * dd[0] + g[1] * dd[1] + g[2] * dd[2]);
        lanef dp[3], du = (lanef)(0.0f), dv = (lanef)(0.0f);
        for (int c = 0; c < 3; ++c) {
            dp[c] = dtr * d[c] + tr * dd[c];
            du += gu[c] * dp[c];
            dv += gv[c] * dp[c];
        }
        clbl_to_uv(cam, du, dv, &js[q], &jt[q]);
    }
    clbl_footprint_rows(js, jt, sigma_px, ky, l1, h, sig);
}

/* Footprint (sigma_s, sigma_t, Sigma_st): l1 == 0 gives docs/method.md's diagonal
 * sigma_px * |row of J|_2 and the cross term, l1 != 0 the paper's |row of J|_1 (no sigma_px).
 * J is analytic: dD/dx = k R, dD/dy = -k U, dt/dq = h dD.z/dq / D.z^2,
 * dP/dq = dt/dq D + t dD/dq. Misses give 0.  clbl_footprint_y scales the
 * filter's y extent by ky (the horizon strata's narrower rows). */
void clbl_footprint_y(__global const float *cam, lanef x, lanef y, float sigma_px, lanef ky,
                      int l1, lanef *sig)
{
    lanef d[3], safe_dz;
    clbl_ray(cam, x, y, d);
    if (clbl_geometry(cam) != CLBL_GEO_PLANE) {
        clbl_footprint_quadric(cam, d, sigma_px, ky, l1, sig);
        return;
    }
    lanei h = clbl_hit(d[2], &safe_dz);
    float k = cam[CLBL_CAM_K], height = cam[CLBL_CAM_POS + 2];
    lanef inv_dz = 1.0f / safe_dz;  /* the one division: dt/dq = -t dD.z/dq / D.z */
    lanef tr = -height * inv_dz;
    lanef js[2], jt[2];
    for (int q = 0; q < 2; ++q) {
        /* dD/dx = k R (q = 0), dD/dy = -k U (q = 1) */
        int base = q == 0 ? CLBL_CAM_R : CLBL_CAM_U;
        float sgn = q == 0 ? k : -k;
        float dd0 = sgn * cam[base], dd1 = sgn * cam[base + 1], dd2 = sgn * cam[base + 2];
        lanef dtr = -tr * dd2 * inv_dz;
        clbl_to_uv(cam, dtr * d[0] + tr * dd0, dtr * d[1] + tr * dd1, &js[q], &jt[q]);
    }
    clbl_footprint_rows(js, jt, sigma_px, ky, l1, h, sig);
}

void clbl_footprint(__global const float *cam, lanef x, lanef y, float sigma_px, int l1,
                    lanef *sig)
{
    clbl_footprint_y(cam, x, y, sigma_px, (lanef)(1.0f), l1, sig);
}

/* The horizon, for band-limited renders (one shading sample, footprint-aware).
 *
 * The camera never rolls, so the horizon is the row y_h and the plane lies on
 * the side where D.z < 0; D = side (Y - y_h) is a row's depth into the plane in
 * pixels.  Under the Gaussian pixel filter at row y the depth is normal with
 * mean d = side (y - y_h) and sd sigma_px, and the plane's coverage is
 * Phi(d / sigma_px).  Near the horizon the footprint's linearization fails
 * (texture coordinates grow like 1 / D), so pixels within the band below are
 * integrated over depth strata instead of shaded once: CLBL_STRATA intervals of
 * D with geometric bounds towards the horizon, each shaded at its conditional
 * mean row with the footprint of its conditional sd in y (a truncated normal),
 * weighted by its mass.  The masses sum to the coverage; the rest of the
 * filter sees the background.  Farther than CLBL_BAND_BELOW filter widths into
 * the plane a pixel is one sample at its centre, as without coverage; beyond
 * CLBL_BAND_ABOVE widths above the horizon it is background. */
/* (CLBL_STRATUM_BOUNDS: the strata bounds on D / sigma_px; the last is "infinity" for Phi
 * and phi) */

/* The depth of row y into the plane in filter widths (d / sigma_px, d: the signed depth of
 * the row's centre) is u = (y - h.x) * h.y for h = clbl_horizon(...): the horizon's row and
 * side / sigma_px, scalars of the view.  A quadric fills the frame: no horizon, u = 1e30. */
float2 clbl_horizon(__global const float *cam, float sigma_px)
{
    if (clbl_geometry(cam) != CLBL_GEO_PLANE)
        return (float2)(-1e30f, 1.0f);
    float side = cam[CLBL_CAM_DZDY] < 0.0f ? 1.0f : -1.0f;
    return (float2)(cam[CLBL_CAM_HORIZON], side / sigma_px);
}

/* Stratum k at depths u (in filter widths): mass, row to shade at, and the sd of
 * its rows as a fraction of sigma_px. */
lanef clbl_stratum(__global const float *cam, lanef u, float sigma_px, int k,
                   lanef *yk, lanef *sdk)
{
    float side = cam[CLBL_CAM_DZDY] < 0.0f ? 1.0f : -1.0f;
    lanef a = CLBL_STRATUM_BOUNDS[k] - u, b = CLBL_STRATUM_BOUNDS[k + 1] - u;
    lanef ea = exp(-0.5f * a * a), eb = exp(-0.5f * b * b);
    lanef pa = 0.3989422804014327f * ea, pb = 0.3989422804014327f * eb;
    /* Phi(b) - Phi(a) (lanemath.cl: absolute error <= 3e-7, so a far stratum's mass is noise
     * of that size, which the clamps below keep harmless) */
    lanef m = clbl_phi_lanes(b, eb) - clbl_phi_lanes(a, ea);
    lanei live = isgreater(m, (lanef)(1e-12f));
    lanef mm = select((lanef)(1.0f), m, live);
    /* truncated-normal mean and variance on [a, b], clamped against cancellation */
    lanef mean = clamp((pa - pb) / mm, a, b);
    lanef var = 1.0f + (a * pa - b * pb) / mm - mean * mean;
    *sdk = sqrt(clamp(var, 0.0f, 1.0f));
    lanef depth = fmax(sigma_px * (u + mean), 1e-3f);  /* strictly on the plane */
    *yk = cam[CLBL_CAM_HORIZON] + side * depth;
    return select((lanef)(0.0f), m, live);
}

/* PCG-RXS-M-XS 32-bit output permutation (same as sampling.pcg_u32). */
uint clbl_pcg(uint v)
{
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

/* Per-pixel hash, bit-exact with sampling.hash_u32. */
uint clbl_hash(uint seed, uint pixel)
{
    return clbl_pcg(pixel + clbl_pcg(seed));
}

/* Toroidal pattern shift per lane's pixel index (sampling.pixel_shifts):
 * the top 24 bits of hash and pcg(hash), exact in float. The hash is scalar
 * uint, so lanes are visited one by one through their scalar elements. */
void clbl_pixel_shift(uint seed, lanei pixel, lanef *sx, lanef *sy)
{
    const int *pix = (const int *)&pixel;
    float *ox = (float *)sx, *oy = (float *)sy;
    for (int l = 0; l < CLBL_LANES; ++l) {
        uint h1 = clbl_hash(seed, (uint)pix[l]);
        ox[l] = (float)(h1 >> 8) * 5.9604644775390625e-08f;
        oy[l] = (float)(clbl_pcg(h1) >> 8) * 5.9604644775390625e-08f;
    }
}

/* Box-Muller: uniforms to Gaussian offsets in pixels (sampling.gauss_offset). */
void clbl_gauss_offset(lanef u1, lanef u2, float sigma_px, lanef *dx, lanef *dy)
{
    lanef radius = sigma_px * sqrt(-2.0f * log(fmax(u1, CLBL_U_TINY)));
    lanef c;
    lanef sn = sincos(6.283185307179586f * u2, &c);
    *dx = radius * c;
    *dy = radius * sn;
}

/* Offset of one pattern point p for every lane, given the lanes' shifts:
 * wrap p + s once into [0,1) (exact, as in sampling.shifted_pattern), then
 * Box-Muller. */
void clbl_sample_offset(float2 p, lanef sx, lanef sy, float sigma_px, lanef *dx, lanef *dy)
{
    lanef u1 = p.x + sx, u2 = p.y + sy;
    u1 = select(u1, u1 - 1.0f, isgreaterequal(u1, (lanef)(1.0f)));
    u2 = select(u2, u2 - 1.0f, isgreaterequal(u2, (lanef)(1.0f)));
    clbl_gauss_offset(u1, u2, sigma_px, dx, dy);
}

#endif /* CLBL_SCENE_CL */
