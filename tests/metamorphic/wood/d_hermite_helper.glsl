// wood: smoothstep written out by hand in a helper (clamped ramp, then the
// Hermite polynomial t^2 (3 - 2t)), as in code ported from languages without it.
float hermite(in float a, in float b, in float x)
{
    float t = clamp((x - a) / (b - a), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

vec3 shade(vec2 uv)
{
    vec2 p = 0.5 * uv;
    float r = 6.0 * length(p - vec2(0.3, -3.0)) + 1.2 * pnoise(3.0 * p);
    float ring = fract(r);
    float band = hermite(0.0, 0.35, ring) * (1.0 - hermite(0.65, 1.0, ring));
    float grain = 0.9 + 0.1 * pnoise(vec2(40.0 * p.x, 4.0 * p.y));
    return mix(vec3(0.86, 0.63, 0.38), vec3(0.46, 0.27, 0.12), band) * grain;
}
