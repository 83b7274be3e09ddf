// noise2: the colour ramp's mixes written out as a + (b - a) k, min(max()) for
// the clamp, and the loop's updates as p = p * 2 + ..., amp = amp / 2.
vec3 shade(vec2 uv)
{
    vec2 p = uv * 1.5;
    float n = 0.0;
    float amp = 0.6;
    for (int i = 0; i < 3; i++) {
        n = n + amp * pnoise(p);
        p = p * 2.0 + vec2(7.0, 3.0);
        amp = amp / 2.0;
    }
    float t = min(max(0.5 + n, 0.0), 1.0);
    vec3 deep = vec3(0.10, 0.20, 0.50);
    vec3 sand = vec3(0.90, 0.80, 0.35);
    vec3 c = deep + (sand - deep) * smoothstep(0.35, 0.50, t);
    return c + (vec3(0.75, 0.20, 0.10) - c) * smoothstep(0.55, 0.70, t);
}
