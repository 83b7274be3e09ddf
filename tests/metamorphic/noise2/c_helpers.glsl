// noise2: an fbm helper with the loop inside and a colour-ramp helper returning
// vec3, both taking `in` parameters.
float fbm(in vec2 p)
{
    float n = 0.0;
    float amp = 0.6;
    for (int i = 0; i < 3; i++) {
        n += amp * pnoise(p);
        p = 2.0 * p + vec2(7.0, 3.0);
        amp *= 0.5;
    }
    return n;
}

vec3 ramp(in float t)
{
    vec3 c = mix(vec3(0.10, 0.20, 0.50), vec3(0.90, 0.80, 0.35), smoothstep(0.35, 0.50, t));
    return mix(c, vec3(0.75, 0.20, 0.10), smoothstep(0.55, 0.70, t));
}

vec3 shade(vec2 uv)
{
    return ramp(saturate(0.5 + fbm(1.5 * uv)));
}
