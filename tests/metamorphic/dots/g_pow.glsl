// dots: the squares as pow(x, 2.0) of the absolute offsets, and the radius
// test on the square root: sqrt(pow + pow) < 0.35.
float shade(vec2 uv)
{
    vec2 d = abs(fract(4.0 * uv) - 0.5);
    return sqrt(pow(d.x, 2.0) + pow(d.y, 2.0)) < 0.35 ? 1.0 : 0.0;
}
