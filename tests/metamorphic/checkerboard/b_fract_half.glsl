// checkerboard: the parity of the square index as 2 fract(k / 2) (0 or 1 for
// an integer k), with k the vec2 floor's components summed.
float shade(vec2 uv)
{
    vec2 cell = floor(uv);
    return 2.0 * fract(0.5 * (cell.x + cell.y));
}
