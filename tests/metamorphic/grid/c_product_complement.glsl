// grid: De Morgan: off the lines where both distances are >= 0.05, so the grid
// is 1 - step(0.05, ds) * step(0.05, dt), on vec2 code.
float shade(vec2 uv)
{
    vec2 away = step(vec2(0.05), abs(fract(uv + 0.5) - 0.5));
    return 1.0 - away.x * away.y;
}
