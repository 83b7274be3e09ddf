// bricks: HLSL spellings: frac, lerp, and saturate(a + b - 1) as the AND of the
// two 0/1 joint tests.
vec3 shade(vec2 uv)
{
    float y = uv.y * 4.0;
    float x = uv.x * 2.0 + 0.5 * mod(floor(y), 2.0);
    float a = step(0.08, frac(x));
    float b = step(0.16, frac(y));
    return lerp(vec3(0.85, 0.85, 0.80), vec3(0.70, 0.25, 0.15), saturate(a + b - 1.0));
}
