// circles1: HLSL flavour: frac for the cell coordinate and saturate(sign(...))
// for the inside test (sign(0.2 - r^2) is 1 inside, -1 outside).
float shade(vec2 uv)
{
    float ss = frac(10.0 * uv.x) - 0.5;
    float tt = frac(10.0 * uv.y) - 0.5;
    return saturate(sign(0.2 - (ss * ss + tt * tt)));
}
