// checkerboard: HLSL frac, the difference of the axes' parities (each 0 or 1
// from frac(x / 2) >= 0.5) taken as abs().
float shade(vec2 uv)
{
    float a = step(0.5, frac(uv.x / 2.0));
    float b = step(0.5, frac(uv.y / 2.0));
    return abs(a - b);
}
