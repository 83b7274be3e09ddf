// noise2: octave i computed from its index in closed form: frequency 2^i,
// amplitude 0.6 / 2^i, shift (2^i - 1)(7, 3), with exp2 and pow of a float counter.
vec3 shade(vec2 uv)
{
    vec2 p = 1.5 * uv;
    float n = 0.0;
    for (int i = 0; i < 3; ++i) {
        float f = exp2(float(i));
        n += 0.6 * pow(0.5, float(i)) * pnoise(f * p + (f - 1.0) * vec2(7.0, 3.0));
    }
    float t = clamp(n + 0.5, 0.0, 1.0);
    vec3 c = mix(vec3(0.10, 0.20, 0.50), vec3(0.90, 0.80, 0.35), smoothstep(0.35, 0.50, t));
    return mix(c, vec3(0.75, 0.20, 0.10), smoothstep(0.55, 0.70, t));
}
