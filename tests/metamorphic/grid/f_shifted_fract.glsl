// grid: a line is where fract(x + 0.05) < 0.1 (the line centred on the integer
// shifted to start at 0), one bool per axis joined with ||.
float shade(vec2 uv)
{
    bool on_s = fract(uv.s + 0.05) < 0.1;
    bool on_t = fract(uv.t + 0.05) < 0.1;
    return on_s || on_t ? 1.0 : 0.0;
}
