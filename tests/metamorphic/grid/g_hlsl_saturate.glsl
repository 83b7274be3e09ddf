// grid: HLSL frac, each axis's line as a 0/1 step, and the union as
// saturate(a + b) (1 on crossings too).
float line(in float x)
{
    return step(abs(frac(x + 0.5) - 0.5), 0.05);
}

float shade(vec2 uv)
{
    return saturate(line(uv.x) + line(uv.y));
}
