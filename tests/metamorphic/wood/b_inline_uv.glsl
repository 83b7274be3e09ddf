// wood: the half-scale point p = 0.5 uv folded into the constants: 6 |p - c|
// = 3 |uv - 2c|, pnoise(3p) = pnoise(1.5 uv), the grain's (40 p.x, 4 p.y) =
// (20 uv.x, 2 uv.y).
vec3 shade(vec2 uv)
{
    float r = 3.0 * length(uv - vec2(0.6, -6.0)) + 1.2 * pnoise(1.5 * uv);
    float ring = fract(r);
    float band = smoothstep(0.0, 0.35, ring) * (1.0 - smoothstep(0.65, 1.0, ring));
    float grain = 0.9 + 0.1 * pnoise(vec2(20.0 * uv.x, 2.0 * uv.y));
    return mix(vec3(0.86, 0.63, 0.38), vec3(0.46, 0.27, 0.12), band) * grain;
}
