inline void clbl_shade(const lanef *in, __global const float *params, lanef *out)
{
    const lanef t0 = floor(in[0] + 0.5f);
    const lanef t1 = floor(in[0]);
    const lanef t2 = t0 - t1;
    const lanef t3 = floor(in[1] + 0.5f);
    const lanef t4 = floor(in[1]);
    const lanef t5 = t3 - t4;
    out[0] = t2 * t5 + (1.0f - t2) * (1.0f - t5);
}
