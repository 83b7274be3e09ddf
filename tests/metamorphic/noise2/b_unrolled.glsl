// noise2: the three fBm octaves unrolled by hand: amplitudes 0.6, 0.3, 0.15 and
// points p, 2p + (7, 3), 4p + (21, 9) written out.
vec3 shade(vec2 uv)
{
    vec2 p = 1.5 * uv;
    float n = 0.6 * pnoise(p)
            + 0.3 * pnoise(2.0 * p + vec2(7.0, 3.0))
            + 0.15 * pnoise(4.0 * p + vec2(21.0, 9.0));
    float t = saturate(0.5 + n);
    vec3 c = mix(vec3(0.10, 0.20, 0.50), vec3(0.90, 0.80, 0.35), smoothstep(0.35, 0.50, t));
    return mix(c, vec3(0.75, 0.20, 0.10), smoothstep(0.55, 0.70, t));
}
