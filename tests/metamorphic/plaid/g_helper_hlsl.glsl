// plaid: a band helper with step written the other way round
// (step(fract, 0.4): 1 where fract <= 0.4), HLSL frac and lerp between the
// colour without and with each band.
float band(in float x)
{
    return step(frac(3.0 * x), 0.4);
}

vec3 shade(vec2 uv)
{
    vec3 base = vec3(0.15, 0.25, 0.20);
    vec3 c = lerp(base, base + vec3(0.50, 0.10, 0.05), band(uv.x));
    return lerp(c, c + vec3(0.30, 0.35, 0.05), band(uv.y));
}
