// brick: the inside of a brick as two centred windows, |fs - 0.5| < 0.45 and
// |ft - 0.5| < 0.4, combined with && in a ternary on colours.
vec3 shade(vec2 uv)
{
    float t = uv.t / 0.5;
    float row = floor(t);
    float s = uv.s + 0.5 * mod(row, 2.0);
    float tone = pnoise(vec2(0.37 * floor(s) + 0.5, 0.61 * row + 0.5));
    vec3 brick = vec3(0.62, 0.22, 0.13) * (0.85 + 0.5 * tone) + 0.04 * pnoise(8.0 * uv);
    bool inside = abs(fract(s) - 0.5) < 0.45 && abs(fract(t) - 0.5) < 0.4;
    return inside ? brick : vec3(0.74, 0.72, 0.68);
}
