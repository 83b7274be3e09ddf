// dots: the offset from the cell centre as p - floor(p) - 0.5, the inside test
// as one minus the outside step on the distance.
float shade(vec2 uv)
{
    vec2 p = 4.0 * uv;
    vec2 d = p - floor(p) - 0.5;
    return 1.0 - step(0.35, length(d));
}
