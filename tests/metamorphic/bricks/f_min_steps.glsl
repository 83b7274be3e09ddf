// bricks: the two joint tests combined with min instead of a product (both are
// 0 or 1), each as one minus a mirrored step.
vec3 shade(vec2 uv)
{
    vec2 p = vec2(uv.s * 2.0, uv.t * 4.0);
    p.x += 0.5 * mod(floor(p.y), 2.0);
    vec2 f = fract(p);
    float brick = min(1.0 - step(f.x, 0.08), 1.0 - step(f.y, 0.16));
    return mix(vec3(0.85, 0.85, 0.80), vec3(0.70, 0.25, 0.15), brick);
}
