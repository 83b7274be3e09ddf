// zigzag: the triangle wave's abs as max(x, -x) and the stripe test as a
// ternary on fract(z) < 0.5.
float shade(vec2 uv)
{
    float x = 2.0 * fract(uv.s) - 1.0;
    float z = 3.0 * uv.t + max(x, -x);
    return fract(z) < 0.5 ? 1.0 : 0.0;
}
