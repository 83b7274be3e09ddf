// circles1: discs of radius sqrt(0.2) on a grid of ten cells per texture unit,
// as length(offset) < radius with the offset computed on vec2 uv at once.
float shade(vec2 uv)
{
    vec2 d = fract(10.0 * uv) - 0.5;
    return length(d) < 0.4472136 ? 1.0 : 0.0;
}
