// softstripe: HLSL saturate for the clamped ramps, 10 (f - 0.2) and
// 10 (0.8 - f), each through the Hermite polynomial, combined with min.
float shade(vec2 uv)
{
    float f = frac(2.0 * uv.s);
    float up = saturate(10.0 * (f - 0.2));
    float down = saturate(10.0 * (0.8 - f));
    float k = min(up, down);
    return k * k * (3.0 - 2.0 * k);
}
