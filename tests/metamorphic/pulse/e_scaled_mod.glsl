// pulse: the comparison scaled by two, mod(2s, 2) >= 1 (the same as
// fract(s) >= 0.5), with the operands swapped: 1.0 <= mod(...).
float shade(vec2 uv)
{
    return 1.0 <= mod(2.0 * uv.s, 2.0) ? 1.0 : 0.0;
}
