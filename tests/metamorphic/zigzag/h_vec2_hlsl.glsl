// zigzag: vec2 code with HLSL frac: the triangle wave from frac(uv).x, the
// chevron coordinate as a dot product with (1, 3).
float shade(vec2 uv)
{
    float h = abs(2.0 * frac(uv).x - 1.0);
    float z = dot(vec2(h, uv.y), vec2(1.0, 3.0));
    return 1.0 - step(0.5, frac(z));
}
