// circles1: the offset from the cell centre as p - (floor(p) + 0.5), the cell's
// corner and centre made explicit, and mod for nothing: everything in vec2.
float shade(vec2 uv)
{
    vec2 p = 10.0 * uv;
    vec2 centre = floor(p) + 0.5;
    vec2 d = p - centre;
    return d.x * d.x + d.y * d.y <= 0.2 ? 1.0 : 0.0;
}
