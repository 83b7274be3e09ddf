// zigzag: mod for both periodic parts, the triangle wave |mod(2s, 2) - 1| and
// the stripe test mod(z, 1) < 0.5 with the operands swapped.
float shade(vec2 uv)
{
    float z = 3.0 * uv.t + abs(mod(2.0 * uv.s, 2.0) - 1.0);
    return 0.5 > mod(z, 1.0) ? 1.0 : 0.0;
}
