/* Band-limited x^n, integer 0 <= n <= CLBL_BL_MAX_POWN (64), GLSL; mirrors its OpenCL twin
 * clbl/kernels/bl_pown.cl (needs bl_common.glsl):
 *   sum_k C(n, 2k) x^(n-2k) m_2k, even kernel moments m_2k = s^2k mu_k with
 *   Gaussian s = w, mu_k = (2k-1)!!; box s = a = sqrt3 w, mu_k = 1/(2k+1);
 *   tent s = T = sqrt6 w, mu_k = 2/((2k+1)(2k+2)).  n = 2 gives x^2 + w^2 for all three.
 * Evaluated by Horner in y = x^2: acc = acc y + C(n,2k) mu_k s^2k, times x for odd n.
 * The loops have constant bounds (GLSL) and break at the OpenCL loop's end. */
#ifndef CLBL_BL_POWN_GLSL
#define CLBL_BL_POWN_GLSL

/* kind 0 Gaussian, 1 box, 2 tent: mu_(k+1) / mu_k */
float clbl_bl_moment_ratio(int kind, int k)
{
    float k1 = float(2 * k + 1);
    if (kind == 0) return k1;
    if (kind == 1) return k1 / (k1 + 2.0);
    return k1 * (k1 + 1.0) / ((k1 + 2.0) * (k1 + 3.0));
}

float clbl_bl_pown_moments(float x, float s2, int n, int kind)
{
    float y = x * x, acc = 0.0, s2k = 1.0;
    float c = 1.0; /* C(n, 2k) mu_k */
    for (int k = 0; k <= CLBL_BL_MAX_POWN / 2; ++k) {
        if (2 * k > n)
            break;
        acc = acc * y + c * s2k;
        c *= float((n - 2 * k) * (n - 2 * k - 1)) / float((2 * k + 1) * (2 * k + 2))
             * clbl_bl_moment_ratio(kind, k);
        s2k *= s2;
    }
    return (n & 1) == 1 ? acc * x : acc;
}

float clbl_bl_pown_gauss(float x, float w, int n)
{
    return clbl_bl_pick(clbl_bl_ipow(x, n), clbl_bl_pown_moments(x, w * w, n, 0), w);
}

float clbl_bl_pown_box(float x, float w, int n)
{
    return clbl_bl_pick(clbl_bl_ipow(x, n), clbl_bl_pown_moments(x, 3.0 * w * w, n, 1), w);
}

float clbl_bl_pown_tent(float x, float w, int n)
{
    return clbl_bl_pick(clbl_bl_ipow(x, n), clbl_bl_pown_moments(x, 6.0 * w * w, n, 2), w);
}

#endif /* CLBL_BL_POWN_GLSL */
