// checkerboard: vec2 code, step(0.5, fract(uv * 0.5)) marks the odd columns and
// rows at once; white where exactly one is odd, |h.x - h.y|.
float shade(vec2 uv)
{
    vec2 h = step(0.5, fract(uv * 0.5));
    return abs(h.x - h.y);
}
