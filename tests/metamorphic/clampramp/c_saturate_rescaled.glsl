// clampramp: the clamp as lo + (hi - lo) * saturate((x - lo) / (hi - lo)).
float shade(vec2 uv)
{
    float x = 2.0 * abs(fract(4.0 * uv.s) - 0.5);
    float c = 0.2 + 0.6 * saturate((x - 0.2) / 0.6);
    return smoothstep(0.0, 1.0, c);
}
