/* Band-limited sin x (needs bl_common.cl): sin x times the kernel's characteristic function at
 * frequency 1: Gaussian exp(-w^2/2), box sinc(a) (a = sqrt3 w = W/2), tent sinc(T/2)^2. */
#ifndef CLBL_BL_SIN_CL
#define CLBL_BL_SIN_CL

lanef clbl_bl_sin_gauss(lanef x, lanef w)
{
    return clbl_bl_pick(sin(x), sin(x) * exp(-0.5f * w * w), w);
}

lanef clbl_bl_sin_box(lanef x, lanef w)
{
    return clbl_bl_pick(sin(x), sin(x) * clbl_bl_sinc(CLBL_BL_SQRT3 * w), w);
}

lanef clbl_bl_sin_tent(lanef x, lanef w)
{
    lanef k = clbl_bl_sinc(0.5f * CLBL_BL_SQRT6 * w);
    return clbl_bl_pick(sin(x), sin(x) * (k * k), w);
}

#endif /* CLBL_BL_SIN_CL */
