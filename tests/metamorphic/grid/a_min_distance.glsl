// grid: white lines of width 0.1 at integer s and t on black: the distance to
// the nearest line per axis, |fract(x + 0.5) - 0.5|, and its min against 0.05.
float shade(vec2 uv)
{
    vec2 d = abs(fract(uv + 0.5) - 0.5);
    return min(d.x, d.y) < 0.05 ? 1.0 : 0.0;
}
