// circles1: a disc helper with `in` parameters and an early return outside the
// disc; the cell coordinate from mod(uv, 0.1) rescaled to the cell.
float disc(in vec2 d, in float r2)
{
    if (dot(d, d) > r2)
        return 0.0;
    return 1.0;
}

float shade(vec2 uv)
{
    vec2 f = mod(uv, 0.1) * 10.0;
    return disc(f - 0.5, 0.2);
}
