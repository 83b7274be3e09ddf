// clampramp: the clamp as a chain of ternaries.
float shade(vec2 uv)
{
    float x = 2.0 * abs(fract(4.0 * uv.s) - 0.5);
    float c = x < 0.2 ? 0.2 : (x > 0.8 ? 0.8 : x);
    return smoothstep(0.0, 1.0, c);
}
