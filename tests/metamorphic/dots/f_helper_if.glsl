// dots: a disc helper with `in` parameters (offset and radius) and an early
// return outside; the cell offset computed in the caller.
float disc(in vec2 d, in float radius)
{
    if (length(d) >= radius) {
        return 0.0;
    }
    return 1.0;
}

float shade(vec2 uv)
{
    vec2 cell = fract(4.0 * uv);
    return disc(cell - vec2(0.5, 0.5), 0.35);
}
