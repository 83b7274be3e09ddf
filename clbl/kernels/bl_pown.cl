/* Band-limited x^n, integer n >= 0 (needs bl_common.cl):
 *   sum_k C(n, 2k) x^(n-2k) m_2k, even kernel moments m_2k = s^2k mu_k with
 *   Gaussian s = w, mu_k = (2k-1)!!; box s = a = sqrt3 w, mu_k = 1/(2k+1);
 *   tent s = T = sqrt6 w, mu_k = 2/((2k+1)(2k+2)).  n = 2 gives x^2 + w^2 for all three.
 * Evaluated by Horner in y = x^2: acc = acc y + C(n,2k) mu_k s^2k, times x for odd n. */
#ifndef CLBL_BL_POWN_CL
#define CLBL_BL_POWN_CL

/* kind 0 Gaussian, 1 box, 2 tent: mu_(k+1) / mu_k */
inline float clbl_bl_moment_ratio(int kind, int k)
{
    float k1 = (float)(2 * k + 1);
    if (kind == 0) return k1;
    if (kind == 1) return k1 / (k1 + 2.0f);
    return k1 * (k1 + 1.0f) / ((k1 + 2.0f) * (k1 + 3.0f));
}

inline lanef clbl_bl_pown_moments(lanef x, lanef s2, int n, int kind)
{
    lanef y = x * x, acc = (lanef)(0.0f), s2k = (lanef)(1.0f);
    float c = 1.0f; /* C(n, 2k) mu_k */
    for (int k = 0; 2 * k <= n; ++k) {
        acc = acc * y + c * s2k;
        c *= (float)((n - 2 * k) * (n - 2 * k - 1)) / (float)((2 * k + 1) * (2 * k + 2))
             * clbl_bl_moment_ratio(kind, k);
        s2k *= s2;
    }
    return (n & 1) ? acc * x : acc;
}

lanef clbl_bl_pown_gauss(lanef x, lanef w, int n)
{
    return clbl_bl_pick(clbl_bl_ipow(x, n), clbl_bl_pown_moments(x, w * w, n, 0), w);
}

lanef clbl_bl_pown_box(lanef x, lanef w, int n)
{
    return clbl_bl_pick(clbl_bl_ipow(x, n), clbl_bl_pown_moments(x, 3.0f * w * w, n, 1), w);
}

lanef clbl_bl_pown_tent(lanef x, lanef w, int n)
{
    return clbl_bl_pick(clbl_bl_ipow(x, n), clbl_bl_pown_moments(x, 6.0f * w * w, n, 2), w);
}

#endif /* CLBL_BL_POWN_CL */
