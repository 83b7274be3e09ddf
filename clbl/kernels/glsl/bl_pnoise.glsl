// clbl band-limited improved Perlin noise, GLSL (330 core and 300 es): the twin of
// clbl/kernels/bl_pnoise.cl, operation for operation on scalars (select(a, b, c) becomes
// c ? b : a; the permutation lookups index clbl_perm directly); clbl/bandlimit/noise.py
// documents the math.  Needs noise.glsl (clbl_perm) and the device library's clbl_erfc (clbl/library/common.py) before it.
#ifndef CLBL_BL_PNOISE_GLSL
#define CLBL_BL_PNOISE_GLSL

const int CLBL_BLP_GAUSS = 0;
const int CLBL_BLP_BOX = 1;
const int CLBL_BLP_TENT = 2;
const float CLBL_BLP_TINY_W = 1e-7;
const float CLBL_BLP_SPLIT = -0.5;
const float CLBL_BLP_KAPPA = 2.1;
const float CLBL_BLP_CAP_GAUSS = 0.3;
const float CLBL_BLP_CAP_BOX = 0.5773502691896258;
const float CLBL_BLP_CAP_TENT = 0.4082482904638631;

float clbl_blp_c4(int k) { return k == CLBL_BLP_GAUSS ? 3.0 : (k == CLBL_BLP_BOX ? 1.8 : 2.4); }
float clbl_blp_c6(int k)
{
    return k == CLBL_BLP_GAUSS ? 15.0 : (k == CLBL_BLP_BOX ? 3.857142857142857 : 7.714285714285714);
}

// Gaussian tail at a >= 0, width s: P = Phi(-a/s), E = exp(-(a/s)^2 / 2) (clbl_erfc of
// clbl/library/common.py where OpenCL uses its own erfcc; both within 4e-7 absolute)
void clbl_blp_tail(float a, float s, out float P, out float E)
{
    float z = a / s;
    P = 0.5 * clbl_erfc(z * 0.7071067811865476);
    E = exp(-0.5 * z * z);
}

// r[0..3] = R_3..R_6 at u for N(0, s^2), given P = Phi(u/s) and E = exp(-(u/s)^2 / 2)
void clbl_blp_ramps_gauss(float u, float s, float P, float E, out float r[4])
{
    float s2 = s * s;
    float r1 = u * P + s * (0.3989422804014327 * E);
    float r2 = u * r1 + s2 * P;
    r[0] = u * r2 + 2.0 * s2 * r1;
    r[1] = u * r[0] + 3.0 * s2 * r2;
    r[2] = u * r[1] + 4.0 * s2 * r[0];
    r[3] = u * r[2] + 5.0 * s2 * r[1];
}

// r[0..3] = R_3..R_6 at u for the box or tent kernel of width s > 0
void clbl_blp_ramps(float u, float s, int k, out float r[4])
{
    float s2 = s * s;
    float h = (k == CLBL_BLP_BOX ? 1.7320508075688772 : 2.449489742783178) * s;
    float m2 = s2, m4 = clbl_blp_c4(k) * (s2 * s2), m6 = clbl_blp_c6(k) * (s2 * s2 * s2);
    float u2 = u * u;
    float beyond[4] = float[4](u2 * u + 3.0 * u * m2, u2 * u2 + 6.0 * u2 * m2 + m4,
                               u2 * u2 * u + 10.0 * u2 * u * m2 + 5.0 * u * m4,
                               u2 * u2 * u2 + 15.0 * u2 * u2 * m2 + 15.0 * u2 * m4 + m6);
    float d = u + h;
    float dn = d * d * d * d;
    float up = max(u, 0.0);
    float un = up * up * up * up * up;
    if (k == CLBL_BLP_TENT)
        dn *= d;
    for (int j = 3; j <= 6; ++j) {
        float inside = k == CLBL_BLP_BOX ? dn / (float(2 * (j + 1)) * h)
                                         : (dn - 2.0 * un) / (float((j + 1) * (j + 2)) * (h * h));
        r[j - 3] = u <= -h ? 0.0 : (u < h ? inside : beyond[j - 3]);
        dn *= d;
        un *= up;
    }
}

// where w <= 1e-7: the ramps of no blur, u+^j
void clbl_blp_unblurred(float u, bool tiny, inout float r[4])
{
    float up = max(u, 0.0);
    float un = up * up * up;
    for (int j = 0; j < 4; ++j) {
        r[j] = tiny ? un : r[j];
        un *= up;
    }
}

void clbl_blp_inner(float tau, float own[4], float other[4], float mid[4], float right[4], int k,
                    float m2, float m4, float m6, out float p0, out float p1)
{
    float u = -tau, u2 = u * u;
    bool near = u > CLBL_BLP_SPLIT;
    float l0 = 1.0 + u2 * u * (10.0 + u * (15.0 + 6.0 * u)) +
               m2 * u * (30.0 + u * (90.0 + 60.0 * u)) + m4 * (15.0 + 30.0 * u);
    float l1 = u + u2 * u2 * (10.0 + u * (15.0 + 6.0 * u)) +
               m2 * u2 * (60.0 + u * (150.0 + 90.0 * u)) + m4 * (10.0 + u * (75.0 + 90.0 * u)) +
               6.0 * m6;
    float left0 = l0 + (10.0 * other[0] + 15.0 * other[1] + 6.0 * other[2]);
    float left1 = l1 - (10.0 * other[0] + 25.0 * other[1] + 21.0 * other[2] + 6.0 * other[3]);
    float far0 = 10.0 * mid[0] - 15.0 * mid[1] + 6.0 * mid[2];
    float far1 = -10.0 * mid[0] + 25.0 * mid[1] - 21.0 * mid[2] + 6.0 * mid[3];
    p0 = (near ? left0 : far0) - (20.0 * own[0] + 12.0 * own[2]);
    p1 = (near ? left1 : far1) - (20.0 * own[1] + 12.0 * own[3]);
    if (k == CLBL_BLP_GAUSS) {
        p0 += 10.0 * right[0] + 15.0 * right[1] + 6.0 * right[2];
        p1 += 10.0 * right[0] + 25.0 * right[1] + 21.0 * right[2] + 6.0 * right[3];
    }
}

void clbl_blp_outer(float near[4], float own[4], out float p0, out float p1)
{
    p0 = 10.0 * near[0] - 15.0 * near[1] + 6.0 * near[2] - (20.0 * own[0] + 12.0 * own[2]);
    p1 = -10.0 * near[0] + 25.0 * near[1] - 21.0 * near[2] + 6.0 * near[3] -
         (20.0 * own[1] + 12.0 * own[3]);
}

// psi^ of one axis at the offsets -1, 0, 1, 2 from floor, g = x - floor(x) (bl_pnoise.cl)
void clbl_blp_axis(float g, float w, int k, out float p0[4], out float p1[4])
{
    bool tiny = w <= CLBL_BLP_TINY_W;
    float s = tiny ? 1.0 : w;
    float gc = 1.0 - g, m = min(g, gc);
    float rg[4], rc[4], rm[4], og[4], oc[4];
    if (k == CLBL_BLP_GAUSS) {
        float pg, eg, pc, ec, po, eo, poc, eoc;
        clbl_blp_tail(g, s, pg, eg);
        clbl_blp_tail(gc, s, pc, ec);
        clbl_blp_tail(1.0 + g, s, po, eo);
        clbl_blp_tail(1.0 + gc, s, poc, eoc);
        bool low = g <= gc;
        clbl_blp_ramps_gauss(-g, s, pg, eg, rg);
        clbl_blp_ramps_gauss(-gc, s, pc, ec, rc);
        clbl_blp_ramps_gauss(m, s, 1.0 - (low ? pg : pc), low ? eg : ec, rm);
        clbl_blp_ramps_gauss(-(1.0 + g), s, po, eo, og);
        clbl_blp_ramps_gauss(-(1.0 + gc), s, poc, eoc, oc);
    } else {
        clbl_blp_ramps(-g, s, k, rg);
        clbl_blp_ramps(-gc, s, k, rc);
        clbl_blp_ramps(m, s, k, rm);
        for (int j = 0; j < 4; ++j) {
            og[j] = 0.0;
            oc[j] = 0.0;
        }
    }
    clbl_blp_unblurred(-g, tiny, rg);
    clbl_blp_unblurred(-gc, tiny, rc);
    clbl_blp_unblurred(m, tiny, rm);
    clbl_blp_unblurred(-(1.0 + g), tiny, og);
    clbl_blp_unblurred(-(1.0 + gc), tiny, oc);
    float s0 = tiny ? 0.0 : s;
    float m2 = s0 * s0, m4 = clbl_blp_c4(k) * (m2 * m2), m6 = clbl_blp_c6(k) * (m2 * m2 * m2);
    float a, b;
    clbl_blp_outer(rg, og, a, b);
    p0[0] = a;
    p1[0] = -b;
    clbl_blp_inner(g, rg, rc, rm, og, k, m2, m4, m6, a, b);
    p0[1] = a;
    p1[1] = g > 0.0 ? -b : b;
    clbl_blp_inner(gc, rc, rg, rm, oc, k, m2, m4, m6, a, b);
    p0[2] = a;
    p1[2] = b;
    clbl_blp_outer(rc, oc, a, b);
    p0[3] = a;
    p1[3] = b;
}

float clbl_blp_atten(float w, float cap) { return 1.0 / (1.0 + CLBL_BLP_KAPPA * max(w - cap, 0.0)); }

float clbl_blp_fade(float t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

float clbl_blp_noise(float x, float y, float ws, float wt, int k, float cap)
{
    float cx = floor(x), cy = floor(y);
    float fx = x - cx, fy = y - cy;
    int ix = int(clamp(cx, -1073741824.0, 1073741824.0));
    int iy = int(clamp(cy, -1073741824.0, 1073741824.0));
    float cs = min(ws, cap), ct = min(wt, cap);
    float a0[4], a1[4], b0[4], b1[4];
    clbl_blp_axis(fx, cs, k, a0, a1);
    clbl_blp_axis(fy, ct, k, b0, b1);
    float acc = 0.0;
    float gx[16], gy[16];
    for (int di = 0; di < 4; ++di) {
        int row = clbl_perm[(ix + di - 1) & 255];
        for (int dj = 0; dj < 4; ++dj) {
            int c = 4 * di + dj;
            int h = clbl_perm[row + ((iy + dj - 1) & 255)] & 7;
            // GRAD_X = (1,-1,1,-1,1,-1,0,0), GRAD_Y = (1,1,-1,-1,0,0,1,-1)
            float odd = float(1 - 2 * (h & 1));
            gx[c] = h < 6 ? odd : 0.0;
            gy[c] = h < 4 ? float(1 - (h & 2)) : (h < 6 ? 0.0 : odd);
            acc += gx[c] * (a1[di] * b0[dj]) + gy[c] * (a0[di] * b1[dj]);
        }
    }
    float u = clbl_blp_fade(fx), v = clbl_blp_fade(fy);
    float n00 = gx[5] * fx + gy[5] * fy;
    float n10 = gx[9] * (fx - 1.0) + gy[9] * fy;
    float n01 = gx[6] * fx + gy[6] * (fy - 1.0);
    float n11 = gx[10] * (fx - 1.0) + gy[10] * (fy - 1.0);
    float e0 = n00 + u * (n10 - n00), e1 = n01 + u * (n11 - n01);
    float exact = e0 + v * (e1 - e0);
    float blurred = acc * (clbl_blp_atten(ws, cap) * clbl_blp_atten(wt, cap));
    return (ws <= CLBL_BLP_TINY_W && wt <= CLBL_BLP_TINY_W) ? exact : blurred;
}

float clbl_bl_pnoise_gauss(float x, float y, float ws, float wt)
{
    return clbl_blp_noise(x, y, ws, wt, CLBL_BLP_GAUSS, CLBL_BLP_CAP_GAUSS);
}

float clbl_bl_pnoise_box(float x, float y, float ws, float wt)
{
    return clbl_blp_noise(x, y, ws, wt, CLBL_BLP_BOX, CLBL_BLP_CAP_BOX);
}

float clbl_bl_pnoise_tent(float x, float y, float ws, float wt)
{
    return clbl_blp_noise(x, y, ws, wt, CLBL_BLP_TENT, CLBL_BLP_CAP_TENT);
}

#endif // CLBL_BL_PNOISE_GLSL
