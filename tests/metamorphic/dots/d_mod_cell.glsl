// dots: in texture units: the cell of size 0.25 from mod(uv, 0.25), its centre
// at 0.125 and the radius 0.0875, with distance().
float shade(vec2 uv)
{
    return distance(mod(uv, 0.25), vec2(0.125)) < 0.0875 ? 1.0 : 0.0;
}
