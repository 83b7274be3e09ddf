// dots: HLSL frac and the inside test as 0.5 + 0.5 sign(r^2 - |d|^2) (0.5 on
// the circle itself, a measure-zero set).
float shade(vec2 uv)
{
    vec2 d = frac(4.0 * uv) - 0.5;
    return 0.5 + 0.5 * sign(0.1225 - dot(d, d));
}
