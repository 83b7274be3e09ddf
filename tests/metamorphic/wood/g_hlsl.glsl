// wood: HLSL spellings: frac for the ring, lerp for the colour blend, and the
// grain as lerp(0.8, 1.0, 0.5 + 0.5 n) = 0.9 + 0.1 n.
vec3 shade(vec2 uv)
{
    vec2 p = uv * 0.5;
    float r = 6.0 * length(p - vec2(0.3, -3.0)) + 1.2 * pnoise(p * 3.0);
    float ring = frac(r);
    float band = smoothstep(0.0, 0.35, ring) * (1.0 - smoothstep(0.65, 1.0, ring));
    float grain = lerp(0.8, 1.0, 0.5 + 0.5 * pnoise(p * vec2(40.0, 4.0)));
    return lerp(vec3(0.86, 0.63, 0.38), vec3(0.46, 0.27, 0.12), band) * grain;
}
