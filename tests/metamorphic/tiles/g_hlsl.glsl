// tiles: HLSL frac, lerp and saturate: the interior as the AND of four 0/1
// steps, saturate(sum - 3).
vec3 shade(vec2 uv)
{
    vec2 p = uv * 2.0;
    vec2 f = frac(p);
    vec2 cell = floor(p);
    float inside = saturate(step(0.05, f.x) + step(f.x, 0.95) + step(0.05, f.y)
                            + step(f.y, 0.95) - 3.0);
    vec3 tile = lerp(vec3(0.90, 0.88, 0.80), vec3(0.20, 0.30, 0.55),
                     abs(mod(cell.x, 2.0) - mod(cell.y, 2.0)));
    return lerp(vec3(0.45, 0.43, 0.40), tile, inside);
}
