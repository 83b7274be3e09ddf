// clbl noise (GLSL twin of clbl/kernels/noise.cl; 330 core and 300 es): improved Perlin
// noise, Gabor noise and their band-limited forms.  Needs clbl_perm[512] before it.
const float clbl_grad_x[8] = float[8](1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 0.0, 0.0);
const float clbl_grad_y[8] = float[8](1.0, 1.0, -1.0, -1.0, 0.0, 0.0, 1.0, -1.0);
const float CLBL_TWO_PI = 6.2831854820251465;
const float CLBL_PI_A2 = 19.63495445251465;
const float CLBL_A2 = 6.25;
const float CLBL_S0_SQ = 0.025464790894703253;
const int CLBL_GABOR_MAX_CELLS = 2;
const float CLBL_GABOR_VAR_CAP = 0.25;  // (CLBL_GABOR_MAX_CELLS / 4)^2

float clbl_fade1(float t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
float clbl_lerp1(float a, float b, float t) { return a + t * (b - a); }
float clbl_grad1(int h, float dx, float dy)
{
    int g = h & 7;
    return clbl_grad_x[g] * dx + clbl_grad_y[g] * dy;
}

float clbl_pnoise(float x, float y)
{
    float fx0 = floor(x), fy0 = floor(y);
    float dx = x - fx0, dy = y - fy0;
    int ix = int(fx0) & 255, iy = int(fy0) & 255;
    int a = clbl_perm[ix] + iy, b = clbl_perm[ix + 1] + iy;
    float u = clbl_fade1(dx), v = clbl_fade1(dy);
    float n00 = clbl_grad1(clbl_perm[a], dx, dy);
    float n10 = clbl_grad1(clbl_perm[b], dx - 1.0, dy);
    float n01 = clbl_grad1(clbl_perm[a + 1], dx, dy - 1.0);
    float n11 = clbl_grad1(clbl_perm[b + 1], dx - 1.0, dy - 1.0);
    return clbl_lerp1(clbl_lerp1(n00, n10, u), clbl_lerp1(n01, n11, u), v);
}

uint clbl_cell_hash(int ci, int cj)
{
    uint h = (uint(ci) * 73856093u) ^ (uint(cj) * 19349663u);
    h ^= h >> 16u;
    h *= 0x7feb352du;
    h ^= h >> 15u;
    h *= 0x846ca68bu;
    return h ^ (h >> 16u);
}
uint clbl_lcg(uint s) { return s * 1664525u + 1013904223u; }
float clbl_unit(uint s) { return float(s >> 8u) * 5.9604644775390625e-08; }

float clbl_gabor_norm(float f)
{
    float e = exp(-CLBL_TWO_PI * f * f / CLBL_A2);
    return 1.0 / sqrt(4.0 * (1.0 + e) / (4.0 * CLBL_A2));
}

float clbl_gabor_sum(float x, float y, float ks, float kt, float es, float et, int rs, int rt)
{
    float cx = floor(x), cy = floor(y);
    float fx = x - cx, fy = y - cy;
    int ix = int(cx), iy = int(cy);
    float acc = 0.0;
    for (int dj = -rt; dj <= rt; ++dj)
        for (int di = -rs; di <= rs; ++di) {
            uint s = clbl_cell_hash(ix + di, iy + dj);
            for (int n = 0; n < 4; ++n) {
                s = clbl_lcg(s);
                float ux = clbl_unit(s);
                s = clbl_lcg(s);
                float uy = clbl_unit(s);
                s = clbl_lcg(s);
                float wt = (s >> 31u) != 0u ? 1.0 : -1.0;
                float dx = fx - (float(di) + ux), dy = fy - (float(dj) + uy);
                float env = exp(-(es * (dx * dx) + et * (dy * dy)));
                acc = acc + wt * env * cos(ks * dx + kt * dy);
            }
        }
    return acc;
}

float clbl_gabor(float x, float y, float f, float om)
{
    float k = CLBL_TWO_PI * f;
    float acc = clbl_gabor_sum(x, y, k * cos(om), k * sin(om), CLBL_PI_A2, CLBL_PI_A2, 1, 1);
    return acc * clbl_gabor_norm(f);
}

float clbl_gabor_var(float vs, float vt, float ks, float kt)
{
    float kps = ks * CLBL_S0_SQ / vs, kpt = kt * CLBL_S0_SQ / vt;
    return sqrt(vs * vt) * (1.0 + exp(-(kps * kps * vs + kpt * kpt * vt)));
}

/* noise.cl's clbl_bl_gabor: exact up to the envelope cap, rescaled beyond it. */
float clbl_bl_gabor(float x, float y, float ws, float wt, float f, float om)
{
    float vs = CLBL_S0_SQ + ws * ws, vt = CLBL_S0_SQ + wt * wt;
    float k = CLBL_TWO_PI * f;
    float ks = k * cos(om), kt = k * sin(om);
    float amp = CLBL_S0_SQ / sqrt(vs * vt) *
                exp(-0.5 * CLBL_S0_SQ * (ks * ks * (ws * ws) / vs + kt * kt * (wt * wt) / vt));
    float cs = min(vs, CLBL_GABOR_VAR_CAP), ct = min(vt, CLBL_GABOR_VAR_CAP);
    float scale = amp * sqrt(clbl_gabor_var(vs, vt, ks, kt) / clbl_gabor_var(cs, ct, ks, kt));
    int rs = int(ceil(4.0 * sqrt(cs)));
    int rt = int(ceil(4.0 * sqrt(ct)));
    float acc = clbl_gabor_sum(x, y, ks * CLBL_S0_SQ / cs, kt * CLBL_S0_SQ / ct,
                               0.5 / cs, 0.5 / ct, rs, rt);
    return acc * scale * clbl_gabor_norm(f);
}
