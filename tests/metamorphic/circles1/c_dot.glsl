// circles1: the squared distance as dot(d, d) of the vec2 offset from the cell
// centre, then step(dot, 0.2) as in the suite.
float shade(vec2 uv)
{
    vec2 d = fract(uv * 10.0) - vec2(0.5);
    return step(dot(d, d), 0.2);
}
