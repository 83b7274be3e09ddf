// brick: the half-brick offset of odd rows as fract(row / 2) (0 or 0.5 for an
// integer row) instead of 0.5 mod(row, 2), and rows counted as floor(2t).
vec3 shade(vec2 uv)
{
    float t = 2.0 * uv.t;
    float row = floor(t);
    float s = uv.s + fract(0.5 * row);
    float column = floor(s);
    float fs = fract(s);
    float ft = fract(t);
    float inside = step(0.05, fs) * step(fs, 0.95) * step(0.1, ft) * step(ft, 0.9);
    float tone = pnoise(vec2(0.37 * column + 0.5, 0.61 * row + 0.5));
    vec3 brick = vec3(0.62, 0.22, 0.13) * (0.85 + 0.5 * tone) + 0.04 * pnoise(8.0 * uv);
    return mix(vec3(0.74, 0.72, 0.68), brick, inside);
}
