// checker: bit operations: the low bit of the exclusive-or of the integer
// half-period indices is 0 where their parities agree.
float shade(vec2 uv)
{
    ivec2 cell = ivec2(floor(2.0 * uv));
    return float(1 - ((cell.x ^ cell.y) & 1));
}
