// perlin: the four fBm octaves unrolled by hand, each octave's point built from
// the last (2p + (17, 31)) in its own local.
float shade(vec2 uv)
{
    vec2 p0 = 2.0 * uv;
    vec2 p1 = 2.0 * p0 + vec2(17.0, 31.0);
    vec2 p2 = 2.0 * p1 + vec2(17.0, 31.0);
    vec2 p3 = 2.0 * p2 + vec2(17.0, 31.0);
    float n = 0.5 * pnoise(p0) + 0.25 * pnoise(p1) + 0.125 * pnoise(p2) + 0.0625 * pnoise(p3);
    return saturate(0.5 + n);
}
