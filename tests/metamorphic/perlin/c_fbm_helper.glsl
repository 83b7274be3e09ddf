// perlin: the fBm loop in a helper function with the octave count as a
// constant, and the grey mapping by clamp.
const int OCTAVES = 4;

float fbm(in vec2 p)
{
    float n = 0.0;
    float amp = 0.5;
    for (int i = 0; i < OCTAVES; i++) {
        n += amp * pnoise(p);
        p = 2.0 * p + vec2(17.0, 31.0);
        amp *= 0.5;
    }
    return n;
}

float shade(vec2 uv)
{
    return clamp(0.5 + fbm(2.0 * uv), 0.0, 1.0);
}
