// noise2: HLSL lerp and saturate, the octave point kept as two scalars updated
// separately, and the colours blended channel by channel.
vec3 shade(vec2 uv)
{
    float x = 1.5 * uv.x;
    float y = 1.5 * uv.y;
    float n = 0.0;
    float amp = 0.6;
    for (int i = 0; i < 3; i++) {
        n += amp * pnoise(vec2(x, y));
        x = 2.0 * x + 7.0;
        y = 2.0 * y + 3.0;
        amp *= 0.5;
    }
    float t = saturate(n + 0.5);
    float a = smoothstep(0.35, 0.50, t);
    float b = smoothstep(0.55, 0.70, t);
    float r = lerp(lerp(0.10, 0.90, a), 0.75, b);
    float g = lerp(lerp(0.20, 0.80, a), 0.20, b);
    float bl = lerp(lerp(0.50, 0.35, a), 0.10, b);
    return vec3(r, g, bl);
}
