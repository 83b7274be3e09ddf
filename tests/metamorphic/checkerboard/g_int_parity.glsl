// checkerboard: integer code: int(floor(s)) + int(floor(t)) and % 2 (negative
// odd sums give -1 in C-style remainder, still != 0).
float shade(vec2 uv)
{
    int k = int(floor(uv.s)) + int(floor(uv.t));
    return k % 2 != 0 ? 1.0 : 0.0;
}
