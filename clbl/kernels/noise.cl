/* clbl noise: improved Perlin noise and sparse-convolution Gabor noise, and their
 * band-limited forms (clbl/noise.py and clbl/bandlimit/noise.py are the references and
 * document the math).  Needs clbl_perm[512], emitted before this file from Python.
 * Table lookups do not vectorize, so each lane runs the scalar code in a loop over the
 * lanes through scalar pointers (as clbl_pixel_shift in scene.cl). */
#ifndef CLBL_NOISE_CL
#define CLBL_NOISE_CL

#define CLBL_GABOR_IMPULSES 4
#define CLBL_GABOR_MAX_CELLS 6
#define CLBL_TWO_PI 6.2831854820251465f
#define CLBL_PI_A2 19.63495445251465f      /* pi a^2, a = 2.5 */
#define CLBL_A2 6.25f
#define CLBL_S0_SQ 0.025464790894703253f   /* 1 / (2 pi a^2) */
#define CLBL_FADE_LO 0.02f
#define CLBL_FADE_HI 0.65f

__constant float clbl_grad_x[8] = {1.0f, -1.0f, 1.0f, -1.0f, 1.0f, -1.0f, 0.0f, 0.0f};
__constant float clbl_grad_y[8] = {1.0f, 1.0f, -1.0f, -1.0f, 0.0f, 0.0f, 1.0f, -1.0f};

float clbl_fade1(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
float clbl_lerp1(float a, float b, float t) { return a + t * (b - a); }
float clbl_grad1(int h, float dx, float dy)
{
    h &= 7;
    return clbl_grad_x[h] * dx + clbl_grad_y[h] * dy;
}

/* float -> int for lattice indices: converting a NaN, an infinity or a value
 * beyond int's range is undefined in C (LLVM may treat it as poison and index
 * anywhere), so such values are clamped first; noise there is meaningless
 * anyway (uv that large only occurs at the horizon). */
int clbl_lattice(float f)
{
    f = isnan(f) ? 0.0f : clamp(f, -1073741824.0f, 1073741824.0f);
    return (int)f;
}

float clbl_pnoise1(float x, float y)
{
    float fx0 = floor(x), fy0 = floor(y);
    float dx = x - fx0, dy = y - fy0;
    int ix = clbl_lattice(fx0) & 255, iy = clbl_lattice(fy0) & 255;
    int a = clbl_perm[ix] + iy, b = clbl_perm[ix + 1] + iy;
    float u = clbl_fade1(dx), v = clbl_fade1(dy);
    float n00 = clbl_grad1(clbl_perm[a], dx, dy);
    float n10 = clbl_grad1(clbl_perm[b], dx - 1.0f, dy);
    float n01 = clbl_grad1(clbl_perm[a + 1], dx, dy - 1.0f);
    float n11 = clbl_grad1(clbl_perm[b + 1], dx - 1.0f, dy - 1.0f);
    return clbl_lerp1(clbl_lerp1(n00, n10, u), clbl_lerp1(n01, n11, u), v);
}

uint clbl_cell_hash(int ci, int cj)
{
    uint h = ((uint)ci * 73856093u) ^ ((uint)cj * 19349663u);
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    return h ^ (h >> 16);
}
uint clbl_lcg(uint s) { return s * 1664525u + 1013904223u; }
float clbl_unit(uint s) { return (float)(s >> 8) * 5.9604644775390625e-08f; }

float clbl_gabor_norm(float f)
{
    float e = exp(-CLBL_TWO_PI * f * f / CLBL_A2);
    return 1.0f / sqrt((float)CLBL_GABOR_IMPULSES * (1.0f + e) / (4.0f * CLBL_A2));
}

/* Sum over the cells within (rs, rt) of the impulses' kernels
 * env(dx, dy) * cos(ks dx + kt dy), env = exp(-(es dx^2 + et dy^2)). */
float clbl_gabor_sum(float x, float y, float ks, float kt, float es, float et, int rs, int rt)
{
    float cx = floor(x), cy = floor(y);
    float fx = x - cx, fy = y - cy;
    int ix = clbl_lattice(cx), iy = clbl_lattice(cy);
    float acc = 0.0f;
    for (int dj = -rt; dj <= rt; ++dj)
        for (int di = -rs; di <= rs; ++di) {
            uint s = clbl_cell_hash(ix + di, iy + dj);
            for (int n = 0; n < CLBL_GABOR_IMPULSES; ++n) {
                s = clbl_lcg(s);
                float ux = clbl_unit(s);
                s = clbl_lcg(s);
                float uy = clbl_unit(s);
                s = clbl_lcg(s);
                float wt = (s >> 31) != 0u ? 1.0f : -1.0f;
                float dx = fx - ((float)di + ux), dy = fy - ((float)dj + uy);
                float env = exp(-(es * (dx * dx) + et * (dy * dy)));
                acc = acc + wt * env * cos(ks * dx + kt * dy);
            }
        }
    return acc;
}

float clbl_gabor1(float x, float y, float f, float om)
{
    float k = CLBL_TWO_PI * f;
    float acc = clbl_gabor_sum(x, y, k * cos(om), k * sin(om), CLBL_PI_A2, CLBL_PI_A2, 1, 1);
    return acc * clbl_gabor_norm(f);
}

/* Gaussian footprint (ws, wt): envelope variance s0^2 + w^2 per axis, frequency scaled by
 * s0^2 / s^2, magnitude s0^2 / (s_s s_t) times the damping (clbl/bandlimit/noise.py). */
float clbl_bl_gabor1(float x, float y, float ws, float wt, float f, float om)
{
    float vs = CLBL_S0_SQ + ws * ws, vt = CLBL_S0_SQ + wt * wt;
    float k = CLBL_TWO_PI * f;
    float ks = k * cos(om), kt = k * sin(om);
    float amp = CLBL_S0_SQ / sqrt(vs * vt) *
                exp(-0.5f * CLBL_S0_SQ * (ks * ks * (ws * ws) / vs + kt * kt * (wt * wt) / vt));
    int rs = min((int)ceil(4.0f * sqrt(vs)), CLBL_GABOR_MAX_CELLS);
    int rt = min((int)ceil(4.0f * sqrt(vt)), CLBL_GABOR_MAX_CELLS);
    float acc = clbl_gabor_sum(x, y, ks * CLBL_S0_SQ / vs, kt * CLBL_S0_SQ / vt,
                               0.5f / vs, 0.5f / vt, rs, rt);
    return acc * amp * clbl_gabor_norm(f);
}

float clbl_bl_pnoise1(float x, float y, float ws, float wt)
{
    float t = clamp((fmax(ws, wt) - CLBL_FADE_LO) / (CLBL_FADE_HI - CLBL_FADE_LO), 0.0f, 1.0f);
    return clbl_pnoise1(x, y) * (1.0f - t * t * (3.0f - 2.0f * t));
}

#define CLBL_LANE_PTR(v) ((const float *)&(v))
lanef clbl_pnoise(lanef x, lanef y)
{
    lanef out;
    float *o = (float *)&out;
    for (int l = 0; l < CLBL_LANES; ++l)
        o[l] = clbl_pnoise1(CLBL_LANE_PTR(x)[l], CLBL_LANE_PTR(y)[l]);
    return out;
}

lanef clbl_gabor(lanef x, lanef y, lanef f, lanef om)
{
    lanef out;
    float *o = (float *)&out;
    for (int l = 0; l < CLBL_LANES; ++l)
        o[l] = clbl_gabor1(CLBL_LANE_PTR(x)[l], CLBL_LANE_PTR(y)[l], CLBL_LANE_PTR(f)[l],
                           CLBL_LANE_PTR(om)[l]);
    return out;
}

lanef clbl_bl_pnoise(lanef x, lanef y, lanef ws, lanef wt)
{
    lanef out;
    float *o = (float *)&out;
    for (int l = 0; l < CLBL_LANES; ++l)
        o[l] = clbl_bl_pnoise1(CLBL_LANE_PTR(x)[l], CLBL_LANE_PTR(y)[l], CLBL_LANE_PTR(ws)[l],
                               CLBL_LANE_PTR(wt)[l]);
    return out;
}

lanef clbl_bl_gabor(lanef x, lanef y, lanef ws, lanef wt, lanef f, lanef om)
{
    lanef out;
    float *o = (float *)&out;
    for (int l = 0; l < CLBL_LANES; ++l)
        o[l] = clbl_bl_gabor1(CLBL_LANE_PTR(x)[l], CLBL_LANE_PTR(y)[l], CLBL_LANE_PTR(ws)[l],
                              CLBL_LANE_PTR(wt)[l], CLBL_LANE_PTR(f)[l], CLBL_LANE_PTR(om)[l]);
    return out;
}

#endif /* CLBL_NOISE_CL */
