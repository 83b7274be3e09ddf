/* clbl noise on OpenCL lanes, hand-written where it pays: sparse-convolution Gabor noise and
 * its band-limited form (clbl/noise.py and clbl/bandlimit/noise.py are the references and
 * document the math), and clbl_lattice, which bl_pnoise.cl shares.  clbl/library/noise.py
 * describes the same functions once for every target; printed for OpenCL, its Gabor ran 1.16x
 * and its band-limited Gabor 2.1x the time of these (bench/noise_library.py), while its plain
 * Perlin noise ran in 0.55x the time of the former lane-serial code here, so programs take
 * pnoise from the library.  Gabor runs on whole lanes (PoCL vectorizes explicit vector code
 * with math builtins, not a scalar loop over the lanes: about 15x faster at 16 lanes,
 * bench/noise.py), with lanemath.cl's inline exp and cos in the impulse loop. */
#ifndef CLBL_NOISE_CL
#define CLBL_NOISE_CL

#define CLBL_GABOR_IMPULSES 4
#define CLBL_GABOR_MAX_CELLS 2
/* (CLBL_GABOR_MAX_CELLS / 4)^2: the widest envelope variance summed exactly */
#define CLBL_GABOR_VAR_CAP 0.25f
#define CLBL_TWO_PI 6.2831854820251465f
#define CLBL_PI_A2 19.63495445251465f      /* pi a^2, a = 2.5 */
#define CLBL_A2 6.25f
#define CLBL_S0_SQ 0.025464790894703253f   /* 1 / (2 pi a^2) */

/* ---- Gabor, on whole lanes -------------------------------------------------------------
 * Everything is lane arithmetic: the cell hash and the LCG on an unsigned lane type (uint32
 * wrap-around, bit-exact with clbl/noise.py), exp and cos on lanef.  The band-limited form
 * visits a per-lane number of cells; the loops run to the maximum over the lanes and mask the
 * cells beyond a lane's own reach, so every lane adds the same terms in the same order as a
 * lane-by-lane loop would (a masked cell adds +0).
 * laneu (the unsigned lane type), as_laneu, convert_lanef_u, CLBL_ANY and clbl_lane_max come
 * from the lane header (clbl/codegen/opencl.py lane_header) and prelude.cl. */

/* clbl_lattice1 on lanes (same clamping, truncating conversion as the (int) cast) */
lanei clbl_lattice(lanef f)
{
    f = select(clamp(f, -1073741824.0f, 1073741824.0f), (lanef)(0.0f), isnan(f));
    return convert_lanei(f);
}

laneu clbl_cell_hash(lanei ci, lanei cj)
{
    laneu h = (as_laneu(ci) * 73856093u) ^ (as_laneu(cj) * 19349663u);
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    return h ^ (h >> 16);
}
laneu clbl_lcg(laneu s) { return s * 1664525u + 1013904223u; }
lanef clbl_unit(laneu s) { return convert_lanef_u(s >> 8) * 5.9604644775390625e-08f; }

lanef clbl_gabor_norm(lanef f)
{
    lanef e = exp(-CLBL_TWO_PI * f * f / CLBL_A2);
    return 1.0f / sqrt((float)CLBL_GABOR_IMPULSES * (1.0f + e) / (4.0f * CLBL_A2));
}

/* Sum over the cells within (rs, rt) (per lane, 0 <= rs, rt <= CLBL_GABOR_MAX_CELLS) of the
 * impulses' kernels env(dx, dy) * cos(ks dx + kt dy), env = exp(-(es dx^2 + et dy^2)). */
lanef clbl_gabor_sum(lanef x, lanef y, lanef ks, lanef kt, lanef es, lanef et, lanei rs,
                     lanei rt)
{
    lanef cx = floor(x), cy = floor(y);
    lanef fx = x - cx, fy = y - cy;
    lanei ix = clbl_lattice(cx), iy = clbl_lattice(cy);
    int ms = clbl_lane_max(rs), mt = clbl_lane_max(rt);
    lanef acc = (lanef)(0.0f);
    for (int dj = -mt; dj <= mt; ++dj) {
        lanei row = (lanei)(abs(dj)) <= rt;
        for (int di = -ms; di <= ms; ++di) {
            lanei live = row & ((lanei)(abs(di)) <= rs);
            if (!CLBL_ANY(live))
                continue;
            laneu s = clbl_cell_hash(ix + di, iy + dj);
            for (int n = 0; n < CLBL_GABOR_IMPULSES; ++n) {
                s = clbl_lcg(s);
                lanef ux = clbl_unit(s);
                s = clbl_lcg(s);
                lanef uy = clbl_unit(s);
                s = clbl_lcg(s);
                lanef wt = convert_lanef_u(s >> 31) * 2.0f - 1.0f; /* +1 if the top bit is set */
                lanef dx = fx - ((float)di + ux), dy = fy - ((float)dj + uy);
                /* lanemath.cl's inline exp and cos: the library calls were 80% of the time */
                lanef env = clbl_exp_neg(-(es * (dx * dx) + et * (dy * dy)));
                lanef wave = clbl_cos_lanes(ks * dx + kt * dy);
                acc = acc + select((lanef)(0.0f), wt * env * wave, live);
            }
        }
    }
    return acc;
}

lanef clbl_gabor(lanef x, lanef y, lanef f, lanef om)
{
    lanef k = CLBL_TWO_PI * f;
    lanef acc = clbl_gabor_sum(x, y, k * cos(om), k * sin(om), (lanef)(CLBL_PI_A2),
                               (lanef)(CLBL_PI_A2), (lanei)(1), (lanei)(1));
    return acc * clbl_gabor_norm(f);
}

/* Gaussian footprint (ws, wt): envelope variance s0^2 + w^2 per axis, frequency scaled by
 * s0^2 / s^2, magnitude s0^2 / (s_s s_t) times the damping (clbl/bandlimit/noise.py).
 * Exact while the envelope's reach 4 s stays within CLBL_GABOR_MAX_CELLS cells; a wider
 * footprint sums the kernels of the widest exact one (s capped per axis) and rescales
 * them to the exact filtered noise's standard deviation. */
lanef clbl_gabor_var(lanef vs, lanef vt, lanef ks, lanef kt)
{
    /* variance of the filtered noise up to a constant: s_s s_t (1 + e^(-(k'_s^2 s_s^2 + ...))) */
    lanef kps = ks * CLBL_S0_SQ / vs, kpt = kt * CLBL_S0_SQ / vt;
    return sqrt(vs * vt) * (1.0f + exp(-(kps * kps * vs + kpt * kpt * vt)));
}

lanef clbl_bl_gabor(lanef x, lanef y, lanef ws, lanef wt, lanef f, lanef om)
{
    const float cap = CLBL_GABOR_VAR_CAP;
    lanef vs = CLBL_S0_SQ + ws * ws, vt = CLBL_S0_SQ + wt * wt;
    lanef k = CLBL_TWO_PI * f;
    lanef ks = k * cos(om), kt = k * sin(om);
    lanef amp = CLBL_S0_SQ / sqrt(vs * vt) *
                exp(-0.5f * CLBL_S0_SQ * (ks * ks * (ws * ws) / vs + kt * kt * (wt * wt) / vt));
    /* fmin also maps a NaN width to the cap */
    lanef cs = fmin(vs, (lanef)(cap)), ct = fmin(vt, (lanef)(cap));
    lanef scale = amp * sqrt(clbl_gabor_var(vs, vt, ks, kt) / clbl_gabor_var(cs, ct, ks, kt));
    lanei rs = convert_lanei(ceil(4.0f * sqrt(cs)));
    lanei rt = convert_lanei(ceil(4.0f * sqrt(ct)));
    lanef acc = clbl_gabor_sum(x, y, ks * CLBL_S0_SQ / cs, kt * CLBL_S0_SQ / ct, 0.5f / cs,
                               0.5f / ct, rs, rt);
    return acc * scale * clbl_gabor_norm(f);
}

#endif /* CLBL_NOISE_CL */
