// clampramp: the clamp written as min(max(x, lo), hi).
float shade(vec2 uv)
{
    float x = 2.0 * abs(fract(4.0 * uv.s) - 0.5);
    return smoothstep(0.0, 1.0, min(max(x, 0.2), 0.8));
}
