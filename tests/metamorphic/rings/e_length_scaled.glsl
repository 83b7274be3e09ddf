// rings: the scale applied before the length, |3 uv|, and an if with an early
// return on the inner half.
float shade(vec2 uv)
{
    float f = fract(length(3.0 * uv));
    if (f < 0.5)
        return 0.0;
    return 1.0;
}
