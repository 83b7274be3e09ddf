// brick: HLSL spellings (frac, lerp), and the inside test from the distance to
// the nearest joint, min(f, 1 - f), compared with the joint's half-width per axis.
vec3 shade(vec2 uv)
{
    float t = uv.y * 2.0;
    float row = floor(t);
    float s = uv.x + 0.5 * mod(row, 2.0);
    float fs = frac(s);
    float ft = frac(t);
    float inside = step(0.05, min(fs, 1.0 - fs)) * step(0.1, min(ft, 1.0 - ft));
    float tone = pnoise(vec2(0.37 * floor(s) + 0.5, 0.61 * row + 0.5));
    vec3 brick = vec3(0.62, 0.22, 0.13) * (0.85 + 0.5 * tone) + 0.04 * pnoise(8.0 * uv);
    return lerp(vec3(0.74, 0.72, 0.68), brick, inside);
}
