// brick: a helper band(x, m) = step(m, x) - step(1 - m, x), 1 on [m, 1 - m),
// for each axis, and the brick colour from a second helper.
float band(in float x, in float m)
{
    return step(m, x) - step(1.0 - m, x);
}

vec3 brick_colour(in float column, in float row, in vec2 uv)
{
    float tone = pnoise(vec2(0.37 * column + 0.5, 0.61 * row + 0.5));
    return vec3(0.62, 0.22, 0.13) * (0.85 + 0.5 * tone) + 0.04 * pnoise(8.0 * uv);
}

vec3 shade(vec2 uv)
{
    float t = 2.0 * uv.t;
    float row = floor(t);
    float s = uv.s + 0.5 * mod(row, 2.0);
    float inside = band(fract(s), 0.05) * band(fract(t), 0.1);
    return mix(vec3(0.74, 0.72, 0.68), brick_colour(floor(s), row, uv), inside);
}
