/* Band-limited cos x (needs bl_common.cl): cos x times the kernel's characteristic function at
 * frequency 1: Gaussian exp(-w^2/2), box sinc(a) (a = sqrt3 w = W/2), tent sinc(T/2)^2. */
#ifndef CLBL_BL_COS_CL
#define CLBL_BL_COS_CL

lanef clbl_bl_cos_gauss(lanef x, lanef w)
{
    return clbl_bl_pick(cos(x), cos(x) * exp(-0.5f * w * w), w);
}

lanef clbl_bl_cos_box(lanef x, lanef w)
{
    return clbl_bl_pick(cos(x), cos(x) * clbl_bl_sinc(CLBL_BL_SQRT3 * w), w);
}

lanef clbl_bl_cos_tent(lanef x, lanef w)
{
    lanef k = clbl_bl_sinc(0.5f * CLBL_BL_SQRT6 * w);
    return clbl_bl_pick(cos(x), cos(x) * (k * k), w);
}

#endif /* CLBL_BL_COS_CL */
