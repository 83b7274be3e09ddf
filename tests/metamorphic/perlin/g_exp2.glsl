// perlin: octave i in closed form, point 2^i (2 uv) + (2^i - 1)(17, 31) and
// amplitude 2^-(i + 1), from exp2 of the counter.
float shade(vec2 uv)
{
    float n = 0.0;
    for (int i = 0; i < 4; i++) {
        float f = exp2(float(i));
        n += exp2(-float(i) - 1.0) * pnoise(f * (2.0 * uv) + (f - 1.0) * vec2(17.0, 31.0));
    }
    return saturate(0.5 + n);
}
