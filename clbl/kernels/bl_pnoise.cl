/* clbl band-limited improved Perlin noise: pnoise convolved with the separable footprint
 * K_ws(x) K_wt(y), exact for the box, tent and Gaussian kernels up to a cap per axis, then
 * clamped and attenuated.  clbl/bandlimit/noise.py documents the math (pnoise as a sum over
 * the 4x4 corners of separable terms g.x psi1 psi0 + g.y psi0 psi1, each psi blurred in closed
 * form by the kernel's ramps R_j) and is the float64 reference; this is the same formulas in
 * float32 on whole lanes, with the ramps shared between the corners of an axis
 * (clbl_blp_axis).  Only the permutation-table lookups run lane by lane (gathers into a
 * private array, then one vector load per corner).  Needs noise.cl (clbl_perm,
 * clbl_lattice) before it.
 *
 * Cost, PoCL on 2 cores (AMD EPYC, AVX-512), Mcalls/s at 16 lanes (fastest of 7 interleaved
 * rounds, 2^17 points in [-40, 40]^2; w = 0.05 / 0.25 / log-uniform 1e-3..1.5 per axis):
 * clbl_pnoise 76 / 81 / 83, the former fade rule 75 / 73 / 74, gauss 24 / 30 / 25 (3.2x
 * pnoise), box 38 / 42 / 42 (2.0x), tent 39 / 34 / 40 (2.1x).  At 1 lane (scalar code, which
 * PoCL does not vectorize) 2.4-6.7 Mcalls/s, 13-35x pnoise. */
#ifndef CLBL_BL_PNOISE_CL
#define CLBL_BL_PNOISE_CL

#define CLBL_BLP_GAUSS 0
#define CLBL_BLP_BOX 1
#define CLBL_BLP_TENT 2
#define CLBL_BLP_TINY_W 1e-7f
#define CLBL_BLP_SPLIT (-0.5f)
#define CLBL_BLP_KAPPA 2.1f
#define CLBL_BLP_CAP_GAUSS 0.3f
#define CLBL_BLP_CAP_BOX 0.5773502691896258f  /* 1/sqrt(3): half-width 1 */
#define CLBL_BLP_CAP_TENT 0.4082482904638631f /* 1/sqrt(6): half-width 1 */

/* m4 / w^4 and m6 / w^6 of the variance-matched kernels (m2 = w^2) */
inline float clbl_blp_c4(int k) { return k == CLBL_BLP_GAUSS ? 3.0f : k == CLBL_BLP_BOX ? 1.8f : 2.4f; }
inline float clbl_blp_c6(int k)
{
    return k == CLBL_BLP_GAUSS ? 15.0f : k == CLBL_BLP_BOX ? 3.857142857142857f : 7.714285714285714f;
}

/* Gaussian tail at a >= 0, width s: *P = Phi(-a/s), *E = exp(-(a/s)^2 / 2) */
inline void clbl_blp_tail(lanef a, lanef s, lanef *P, lanef *E)
{
    lanef z = a / s;
    *E = exp(-0.5f * z * z);
    *P = clbl_phi_lanes(-z, *E);  /* lanemath.cl */
}

/* r[0..3] = R_3..R_6 at u for N(0, s^2), given P = Phi(u/s) and E = exp(-(u/s)^2 / 2):
 * partial moments of N(u, s^2), R_j = u R_(j-1) + (j-1) s^2 R_(j-2) */
inline void clbl_blp_ramps_gauss(lanef u, lanef s, lanef P, lanef E, lanef *r)
{
    lanef s2 = s * s;
    lanef r1 = u * P + s * (0.3989422804014327f * E);
    lanef r2 = u * r1 + s2 * P;
    r[0] = u * r2 + 2.0f * s2 * r1;
    r[1] = u * r[0] + 3.0f * s2 * r2;
    r[2] = u * r[1] + 4.0f * s2 * r[0];
    r[3] = u * r[2] + 5.0f * s2 * r[1];
}

/* r[0..3] = R_3..R_6 at u, R_j(u) = E[(u - e)+^j] for the box or tent kernel of width s > 0:
 * 0 left of the support, the local polynomial inside, the moments E[(u - e)^j] right of it */
inline void clbl_blp_ramps(lanef u, lanef s, int k, lanef *r)
{
    lanef s2 = s * s;
    lanef h = (k == CLBL_BLP_BOX ? 1.7320508075688772f : 2.449489742783178f) * s;
    lanef m2 = s2, m4 = clbl_blp_c4(k) * (s2 * s2), m6 = clbl_blp_c6(k) * (s2 * s2 * s2);
    lanef u2 = u * u;
    lanef beyond[4] = {u2 * u + 3.0f * u * m2, u2 * u2 + 6.0f * u2 * m2 + m4,
                       u2 * u2 * u + 10.0f * u2 * u * m2 + 5.0f * u * m4,
                       u2 * u2 * u2 + 15.0f * u2 * u2 * m2 + 15.0f * u2 * m4 + m6};
    lanef d = u + h;
    lanef dn = d * d * d * d; /* d^(j+1) (box) or d^(j+2) (tent), from j = 3 */
    lanef up = fmax(u, 0.0f);
    lanef un = up * up * up * up * up;
    if (k == CLBL_BLP_TENT)
        dn *= d;
    for (int j = 3; j <= 6; ++j) {
        lanef inside = k == CLBL_BLP_BOX ? dn / ((float)(2 * (j + 1)) * h)
                                         : (dn - 2.0f * un) / ((float)((j + 1) * (j + 2)) * (h * h));
        r[j - 3] = select(select(beyond[j - 3], inside, u < h), (lanef)(0.0f), u <= -h);
        dn *= d;
        un *= up;
    }
}

/* where w <= 1e-7 (tiny, s = 1 there): the ramps of no blur, u+^j */
inline void clbl_blp_unblurred(lanef u, lanei tiny, lanef *r)
{
    lanef up = fmax(u, 0.0f);
    lanef un = up * up * up;
    for (int j = 0; j < 4; ++j) {
        r[j] = select(r[j], un, tiny);
        un *= up;
    }
}

/* (psi0^, psi1^) at u = -tau, 0 <= tau <= 1, of the u <= 0 branches (noise.py): near
 * (tau < 1/2) L^(u) + B.R(-1 - u) + Z.R(u), far A.R(u + 1) + Z.R(u), both + C.R(u - 1)
 * (Gaussian only: 0 for box and tent); own = R(-tau), other = R(-(1 - tau)),
 * mid = R(1 - tau) (used where tau >= 1/2: 1 - tau = min(g, 1 - g)), right = R(-1 - tau) */
inline void clbl_blp_inner(lanef tau, const lanef *own, const lanef *other, const lanef *mid,
                           const lanef *right, int k, lanef m2, lanef m4, lanef m6, lanef *p0,
                           lanef *p1)
{
    lanef u = -tau, u2 = u * u;
    lanei near = u > CLBL_BLP_SPLIT;
    lanef l0 = 1.0f + u2 * u * (10.0f + u * (15.0f + 6.0f * u)) +
               m2 * u * (30.0f + u * (90.0f + 60.0f * u)) + m4 * (15.0f + 30.0f * u);
    lanef l1 = u + u2 * u2 * (10.0f + u * (15.0f + 6.0f * u)) +
               m2 * u2 * (60.0f + u * (150.0f + 90.0f * u)) + m4 * (10.0f + u * (75.0f + 90.0f * u)) +
               6.0f * m6;
    lanef left0 = l0 + (10.0f * other[0] + 15.0f * other[1] + 6.0f * other[2]);
    lanef left1 = l1 - (10.0f * other[0] + 25.0f * other[1] + 21.0f * other[2] + 6.0f * other[3]);
    lanef far0 = 10.0f * mid[0] - 15.0f * mid[1] + 6.0f * mid[2];
    lanef far1 = -10.0f * mid[0] + 25.0f * mid[1] - 21.0f * mid[2] + 6.0f * mid[3];
    *p0 = select(far0, left0, near) - (20.0f * own[0] + 12.0f * own[2]);
    *p1 = select(far1, left1, near) - (20.0f * own[1] + 12.0f * own[3]);
    if (k == CLBL_BLP_GAUSS) {
        *p0 += 10.0f * right[0] + 15.0f * right[1] + 6.0f * right[2];
        *p1 += 10.0f * right[0] + 25.0f * right[1] + 21.0f * right[2] + 6.0f * right[3];
    }
}

/* (psi0^, psi1^) at u = -(1 + tau): far A.R(-tau) + Z.R(-(1 + tau)) */
inline void clbl_blp_outer(const lanef *near, const lanef *own, lanef *p0, lanef *p1)
{
    *p0 = 10.0f * near[0] - 15.0f * near[1] + 6.0f * near[2] - (20.0f * own[0] + 12.0f * own[2]);
    *p1 = -10.0f * near[0] + 25.0f * near[1] - 21.0f * near[2] + 6.0f * near[3] -
          (20.0f * own[1] + 12.0f * own[3]);
}

/* psi^ of one axis at the offsets -1, 0, 1, 2 from floor, g = x - floor(x) in [0, 1): the
 * corners sit at |t| = 1 + g, g, 1 - g, 2 - g, and the branches of their psi^ share ramps:
 * at -g, -(1 - g), +min(g, 1 - g) and (Gaussian; zero for box and tent, whose half-width is
 * <= 1) -(1 + g), -(2 - g), i.e. 5 ramp sets for 8 values instead of 16 (Gaussian: 4 tails,
 * Phi(m) = 1 - Phi(-m)); the outer corners' own R(u - 1) (u - 1 <= -2) is dropped.  psi1 is
 * odd: at t > 0 (offsets -1 and 0) its sign changes. */
inline void clbl_blp_axis(lanef g, lanef w, int k, lanef *p0, lanef *p1)
{
    lanei tiny = w <= CLBL_BLP_TINY_W;
    lanef s = select(w, (lanef)(1.0f), tiny);
    lanef gc = 1.0f - g, m = fmin(g, gc);
    lanef rg[4], rc[4], rm[4], og[4], oc[4];
    if (k == CLBL_BLP_GAUSS) {
        lanef pg, eg, pc, ec, po, eo, poc, eoc;
        clbl_blp_tail(g, s, &pg, &eg);
        clbl_blp_tail(gc, s, &pc, &ec);
        clbl_blp_tail(1.0f + g, s, &po, &eo);
        clbl_blp_tail(1.0f + gc, s, &poc, &eoc);
        lanei low = g <= gc;
        clbl_blp_ramps_gauss(-g, s, pg, eg, rg);
        clbl_blp_ramps_gauss(-gc, s, pc, ec, rc);
        clbl_blp_ramps_gauss(m, s, 1.0f - select(pc, pg, low), select(ec, eg, low), rm);
        clbl_blp_ramps_gauss(-(1.0f + g), s, po, eo, og);
        clbl_blp_ramps_gauss(-(1.0f + gc), s, poc, eoc, oc);
    } else {
        clbl_blp_ramps(-g, s, k, rg);
        clbl_blp_ramps(-gc, s, k, rc);
        clbl_blp_ramps(m, s, k, rm);
        for (int j = 0; j < 4; ++j)
            og[j] = oc[j] = (lanef)(0.0f);
    }
    clbl_blp_unblurred(-g, tiny, rg);
    clbl_blp_unblurred(-gc, tiny, rc);
    clbl_blp_unblurred(m, tiny, rm);
    clbl_blp_unblurred(-(1.0f + g), tiny, og);
    clbl_blp_unblurred(-(1.0f + gc), tiny, oc);
    lanef s0 = select(s, (lanef)(0.0f), tiny);
    lanef m2 = s0 * s0, m4 = clbl_blp_c4(k) * (m2 * m2), m6 = clbl_blp_c6(k) * (m2 * m2 * m2);
    clbl_blp_outer(rg, og, &p0[0], &p1[0]);
    clbl_blp_inner(g, rg, rc, rm, og, k, m2, m4, m6, &p0[1], &p1[1]);
    clbl_blp_inner(gc, rc, rg, rm, oc, k, m2, m4, m6, &p0[2], &p1[2]);
    clbl_blp_outer(rc, oc, &p0[3], &p1[3]);
    p1[0] = -p1[0];
    p1[1] = select(p1[1], -p1[1], g > 0.0f);
}

/* 1 below the cap, 1 / (1 + kappa (w - cap)) beyond it (tends to the mean 0) */
inline lanef clbl_blp_atten(lanef w, float cap)
{
    return 1.0f / (1.0f + CLBL_BLP_KAPPA * fmax(w - cap, 0.0f));
}

inline lanef clbl_blp_fade(lanef t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

/* sum over the 4x4 corners at offsets -1..2 from floor(p); where both widths are tiny, the
 * lerps of pnoise itself on the middle 2x2 corners (clbl_pnoise1's operations, so equal) */
lanef clbl_blp_noise(lanef x, lanef y, lanef ws, lanef wt, int k, float cap)
{
    lanef cx = floor(x), cy = floor(y);
    lanef fx = x - cx, fy = y - cy;
    lanei ix = clbl_lattice(cx), iy = clbl_lattice(cy);
    lanef cs = fmin(ws, cap), ct = fmin(wt, cap);
    lanef a0[4], a1[4], b0[4], b1[4];
    clbl_blp_axis(fx, cs, k, a0, a1);
    clbl_blp_axis(fy, ct, k, b0, b1);
    int hash[16 * CLBL_LANES];
    const int *li = (const int *)&ix, *lj = (const int *)&iy;
    for (int l = 0; l < CLBL_LANES; ++l)
        for (int di = 0; di < 4; ++di) {
            int row = clbl_perm[(li[l] + di - 1) & 255];
            for (int dj = 0; dj < 4; ++dj)
                hash[(4 * di + dj) * CLBL_LANES + l] = clbl_perm[row + ((lj[l] + dj - 1) & 255)];
        }
    lanef acc = (lanef)(0.0f), gx[16], gy[16];
    for (int c = 0; c < 16; ++c) {
        lanei h = CLBL_VLOADI(c, hash) & 7;
        /* GRAD_X = (1,-1,1,-1,1,-1,0,0), GRAD_Y = (1,1,-1,-1,0,0,1,-1) */
        lanef odd = convert_lanef(1 - 2 * (h & 1));
        gx[c] = select((lanef)(0.0f), odd, h < 6);
        gy[c] = select(select(odd, (lanef)(0.0f), h < 6), convert_lanef(1 - (h & 2)), h < 4);
        acc += gx[c] * (a1[c / 4] * b0[c % 4]) + gy[c] * (a0[c / 4] * b1[c % 4]);
    }
    lanef u = clbl_blp_fade(fx), v = clbl_blp_fade(fy);
    lanef n00 = gx[5] * fx + gy[5] * fy;
    lanef n10 = gx[9] * (fx - 1.0f) + gy[9] * fy;
    lanef n01 = gx[6] * fx + gy[6] * (fy - 1.0f);
    lanef n11 = gx[10] * (fx - 1.0f) + gy[10] * (fy - 1.0f);
    lanef e0 = n00 + u * (n10 - n00), e1 = n01 + u * (n11 - n01);
    lanef exact = e0 + v * (e1 - e0);
    lanef blurred = acc * (clbl_blp_atten(ws, cap) * clbl_blp_atten(wt, cap));
    return select(blurred, exact, (ws <= CLBL_BLP_TINY_W) & (wt <= CLBL_BLP_TINY_W));
}

lanef clbl_bl_pnoise_gauss(lanef x, lanef y, lanef ws, lanef wt)
{
    return clbl_blp_noise(x, y, ws, wt, CLBL_BLP_GAUSS, CLBL_BLP_CAP_GAUSS);
}

lanef clbl_bl_pnoise_box(lanef x, lanef y, lanef ws, lanef wt)
{
    return clbl_blp_noise(x, y, ws, wt, CLBL_BLP_BOX, CLBL_BLP_CAP_BOX);
}

lanef clbl_bl_pnoise_tent(lanef x, lanef y, lanef ws, lanef wt)
{
    return clbl_blp_noise(x, y, ws, wt, CLBL_BLP_TENT, CLBL_BLP_CAP_TENT);
}

#endif /* CLBL_BL_PNOISE_CL */
