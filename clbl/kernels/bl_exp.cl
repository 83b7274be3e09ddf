/* Band-limited exp x (needs bl_common.cl): exp x times the kernel's moment generating function
 * E[e^e]: Gaussian exp(x + w^2/2), box sinh(a)/a (a = sqrt3 w), tent (sinh(T/2) / (T/2))^2. */
#ifndef CLBL_BL_EXP_CL
#define CLBL_BL_EXP_CL

lanef clbl_bl_exp_gauss(lanef x, lanef w)
{
    return clbl_bl_pick(exp(x), exp(x + 0.5f * w * w), w);
}

lanef clbl_bl_exp_box(lanef x, lanef w)
{
    return clbl_bl_pick(exp(x), exp(x) * clbl_bl_sinhc(CLBL_BL_SQRT3 * w), w);
}

lanef clbl_bl_exp_tent(lanef x, lanef w)
{
    lanef k = clbl_bl_sinhc(0.5f * CLBL_BL_SQRT6 * w);
    return clbl_bl_pick(exp(x), exp(x) * (k * k), w);
}

#endif /* CLBL_BL_EXP_CL */
