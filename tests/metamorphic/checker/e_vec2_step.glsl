// checker: vec2 code: h = step(0.5, fract(uv)) marks the second halves of both
// axes at once, and the squares are white where h.x equals h.y: 1 - |h.x - h.y|.
float shade(vec2 uv)
{
    vec2 h = step(vec2(0.5), fract(uv));
    return 1.0 - abs(h.x - h.y);
}
