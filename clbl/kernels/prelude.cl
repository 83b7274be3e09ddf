/* clbl prelude: GLSL builtins with GLSL semantics, on lanes (lanef/lanei/laneu).
 * Each formula matches clbl/builtins.py's numpy reference operation for
 * operation, so device results agree with the numpy oracle. */
#ifndef CLBL_PRELUDE_CL
#define CLBL_PRELUDE_CL
#define CLBL_OVL __attribute__((overloadable))

CLBL_OVL lanef clbl_abs(lanef x) { return fabs(x); }
CLBL_OVL lanei clbl_abs(lanei x) { return select(x, -x, x < 0); }
CLBL_OVL lanef clbl_sign(lanef x) { return sign(x); }
CLBL_OVL lanei clbl_sign(lanei x)
{
    return select(select((lanei)(0), (lanei)(1), x > 0), (lanei)(-1), x < 0);
}
/* GLSL min/max: y < x ? y : x and x < y ? y : x */
CLBL_OVL lanef clbl_min(lanef x, lanef y) { return select(x, y, y < x); }
CLBL_OVL lanei clbl_min(lanei x, lanei y) { return select(x, y, y < x); }
CLBL_OVL laneu clbl_min(laneu x, laneu y) { return select(x, y, y < x); }
CLBL_OVL lanef clbl_max(lanef x, lanef y) { return select(x, y, x < y); }
CLBL_OVL lanei clbl_max(lanei x, lanei y) { return select(x, y, x < y); }
CLBL_OVL laneu clbl_max(laneu x, laneu y) { return select(x, y, x < y); }
CLBL_OVL lanef clbl_clamp(lanef x, lanef lo, lanef hi) { return clbl_min(clbl_max(x, lo), hi); }
CLBL_OVL lanei clbl_clamp(lanei x, lanei lo, lanei hi) { return clbl_min(clbl_max(x, lo), hi); }
CLBL_OVL laneu clbl_clamp(laneu x, laneu lo, laneu hi) { return clbl_min(clbl_max(x, lo), hi); }
lanef clbl_saturate(lanef x) { return clbl_clamp(x, (lanef)(0.0f), (lanef)(1.0f)); }
/* GLSL fract and mod are floor-based (OpenCL's fmod truncates) */
lanef clbl_fract(lanef x) { return x - floor(x); }
lanef clbl_mod(lanef x, lanef y) { return x - y * floor(x / y); }
lanef clbl_mix(lanef x, lanef y, lanef a) { return x * (1.0f - a) + y * a; }
lanef clbl_step(lanef edge, lanef x) { return select((lanef)(1.0f), (lanef)(0.0f), x < edge); }
lanef clbl_smoothstep(lanef e0, lanef e1, lanef x)
{
    lanef t = clbl_clamp((x - e0) / (e1 - e0), (lanef)(0.0f), (lanef)(1.0f));
    return t * t * (3.0f - 2.0f * t);
}
lanef clbl_inversesqrt(lanef x) { return 1.0f / sqrt(x); }
lanef clbl_radians(lanef x) { return x * 0.017453292519943295f; }
lanef clbl_degrees(lanef x) { return x * 57.29577951308232f; }

/* the largest and smallest element of an int lane group (loop bounds that differ per lane) */
int clbl_lane_max(lanei v)
{
    const int *c = (const int *)&v;
    int m = c[0];
    for (int l = 1; l < CLBL_LANES; ++l)
        m = max(m, c[l]);
    return m;
}
int clbl_lane_min(lanei v)
{
    const int *c = (const int *)&v;
    int m = c[0];
    for (int l = 1; l < CLBL_LANES; ++l)
        m = min(m, c[l]);
    return m;
}

#endif /* CLBL_PRELUDE_CL */
