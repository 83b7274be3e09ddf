// wood: wood grain.  Rings of distance from a far-away log axis, perturbed by
// Perlin noise so the rings wander, then coloured light to dark across each
// ring with two smoothsteps, and modulated by fine noise along the grain.
// Candidates: the noises, the fract of the ring coordinate, the smoothsteps,
// and the ring band as one periodic piecewise function of the ring coordinate.
vec3 shade(vec2 uv)
{
    vec2 p = 0.5 * uv;
    float r = 6.0 * length(p - vec2(0.3, -3.0)) + 1.2 * pnoise(3.0 * p);
    float ring = fract(r);
    float band = smoothstep(0.0, 0.35, ring) * (1.0 - smoothstep(0.65, 1.0, ring));
    vec3 light = vec3(0.86, 0.63, 0.38);
    vec3 dark = vec3(0.46, 0.27, 0.12);
    float grain = 0.9 + 0.1 * pnoise(vec2(40.0 * p.x, 4.0 * p.y));
    return mix(light, dark, band) * grain;
}
