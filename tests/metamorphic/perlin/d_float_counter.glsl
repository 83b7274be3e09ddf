// perlin: a float loop counter over the octaves (0, 1, 2, 3), the amplitude
// written as 0.5 / 2^octave with exp2; the points still accumulate 2p + shift.
float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = 0.0;
    for (float octave = 0.0; octave < 4.0; octave += 1.0) {
        n += 0.5 / exp2(octave) * pnoise(p);
        p = p * 2.0 + vec2(17.0, 31.0);
    }
    return saturate(n + 0.5);
}
