// noise1: superimposed noise.  Three Perlin noises of rising frequency, each
// rotated and shifted against the others, summed with halving amplitudes and
// mapped to grey.  Candidates: the three pnoise calls (each fades towards its
// mean as its footprint approaches its wavelength) and the final saturate.
// (Gabor noise, the builtin gabor(), would suit too, but its OpenCL version is
// still lane-serial and too slow for 2048-sample ground truths.)
float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = pnoise(p)
            + 0.5 * pnoise(vec2(1.6 * p.x - 1.2 * p.y, 1.2 * p.x + 1.6 * p.y) + 5.3)
            + 0.25 * pnoise(vec2(-2.4 * p.x + 3.2 * p.y, 3.2 * p.x + 2.4 * p.y) + 11.7);
    return saturate(0.5 + 0.6 * n);
}
