// perlin: the fBm sum in Horner form, from the finest octave down, each step
// n = (n + pnoise(p_i)) / 2 (so octave i keeps weight 2^-(i + 1)), mapped by
// HLSL lerp: lerp(0, 1, 0.5 + n), then saturate.
float shade(vec2 uv)
{
    vec2 p0 = 2.0 * uv;
    vec2 p1 = 2.0 * p0 + vec2(17.0, 31.0);
    vec2 p2 = 2.0 * p1 + vec2(17.0, 31.0);
    vec2 p3 = 2.0 * p2 + vec2(17.0, 31.0);
    float n = 0.5 * pnoise(p3);
    n = 0.5 * (n + pnoise(p2));
    n = 0.5 * (n + pnoise(p1));
    n = 0.5 * (n + pnoise(p0));
    return saturate(lerp(0.0, 1.0, 0.5 + n));
}
