// step, from sign: 0.5 + 0.5 sign(s) is 0 for s < 0 and 1 for s > 0 (0.5 on the
// line s = 0 itself, a set of measure zero).
float shade(vec2 uv)
{
    return 0.5 + 0.5 * sign(uv.s);
}
