// wood: the distance as sqrt(dot(d, d)), fract as r - floor(r), and the falling
// edge as a smoothstep with reversed edges, smoothstep(1.0, 0.65, x), which is
// 1 - smoothstep(0.65, 1.0, x) by the polynomial's symmetry.
vec3 shade(vec2 uv)
{
    vec2 p = 0.5 * uv;
    vec2 d = p - vec2(0.3, -3.0);
    float r = 6.0 * sqrt(dot(d, d)) + 1.2 * pnoise(3.0 * p);
    float ring = r - floor(r);
    float band = smoothstep(0.0, 0.35, ring) * smoothstep(1.0, 0.65, ring);
    float grain = 0.9 + 0.1 * pnoise(vec2(40.0 * p.x, 4.0 * p.y));
    return mix(vec3(0.86, 0.63, 0.38), vec3(0.46, 0.27, 0.12), band) * grain;
}
