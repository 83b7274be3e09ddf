// grid: an if with || on the two distance tests and an early return.
float shade(vec2 uv)
{
    float ds = abs(uv.s - floor(uv.s + 0.5));
    float dt = abs(uv.t - floor(uv.t + 0.5));
    if (ds < 0.05 || dt < 0.05)
        return 1.0;
    return 0.0;
}
