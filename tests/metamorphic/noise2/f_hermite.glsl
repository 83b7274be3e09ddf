// noise2: the ramp's smoothsteps written by hand (clamped ramp, t^2 (3 - 2t)) in
// a helper, as in code ported from languages without smoothstep.
float hermite(in float a, in float b, in float x)
{
    float k = saturate((x - a) / (b - a));
    return k * k * (3.0 - 2.0 * k);
}

vec3 shade(vec2 uv)
{
    vec2 p = 1.5 * uv;
    float n = 0.0;
    float amp = 0.6;
    for (int i = 0; i < 3; i++) {
        n += amp * pnoise(p);
        p = 2.0 * p + vec2(7.0, 3.0);
        amp *= 0.5;
    }
    float t = saturate(0.5 + n);
    vec3 c = mix(vec3(0.10, 0.20, 0.50), vec3(0.90, 0.80, 0.35), hermite(0.35, 0.50, t));
    return mix(c, vec3(0.75, 0.20, 0.10), hermite(0.55, 0.70, t));
}
