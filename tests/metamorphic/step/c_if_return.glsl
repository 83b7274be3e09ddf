// step, as an if with an early return: 0 left of s = 0, 1 from there on.
// The comparison is the other way round (s < 0 picks the black side).
float shade(vec2 uv)
{
    if (uv.s < 0.0)
        return 0.0;
    return 1.0;
}
