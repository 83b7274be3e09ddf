// wood: the colour blend written out as light + (dark - light) * band, and each
// channel's grain applied through a vec3 constructor of scalar products.
vec3 shade(vec2 uv)
{
    vec2 p = 0.5 * uv;
    float r = 6.0 * length(p - vec2(0.3, -3.0)) + 1.2 * pnoise(3.0 * p);
    float ring = fract(r);
    float rise = smoothstep(0.0, 0.35, ring);
    float fall = smoothstep(0.65, 1.0, ring);
    float band = rise - rise * fall;
    vec3 light = vec3(0.86, 0.63, 0.38);
    vec3 c = light + (vec3(0.46, 0.27, 0.12) - light) * band;
    float grain = 0.9 + 0.1 * pnoise(vec2(40.0 * p.x, 4.0 * p.y));
    return vec3(c.r * grain, c.g * grain, c.b * grain);
}
