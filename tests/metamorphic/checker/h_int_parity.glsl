// checker: integer arithmetic: the parity of the sum of the half-period indices
// by int % 2 (C-style remainder: odd negative sums give -1, still non-zero).
float shade(vec2 uv)
{
    int k = int(floor(2.0 * uv.s) + floor(2.0 * uv.t));
    return k % 2 == 0 ? 1.0 : 0.0;
}
