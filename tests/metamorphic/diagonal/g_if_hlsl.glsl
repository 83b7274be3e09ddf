// diagonal: HLSL frac of the vec2 sum's components and an if with an early
// return on the dark half.
float shade(vec2 uv)
{
    vec2 q = 2.0 * uv;
    if (frac(q.x + q.y) >= 0.5)
        return 0.0;
    return 1.0;
}
