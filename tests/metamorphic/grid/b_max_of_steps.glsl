// grid: the union of the two line sets as the max of two 0/1 lines, each
// 1 - step(0.05, distance to the nearest integer).
float shade(vec2 uv)
{
    float ds = abs(fract(uv.s + 0.5) - 0.5);
    float dt = abs(fract(uv.t + 0.5) - 0.5);
    return max(1.0 - step(0.05, ds), 1.0 - step(0.05, dt));
}
