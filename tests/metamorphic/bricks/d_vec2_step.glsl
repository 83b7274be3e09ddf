// bricks: vec2 code, the brick size as a vec2 divisor and one vec2 step against
// the joint widths; the mask is the product of its components.
const vec2 SIZE = vec2(0.5, 0.25);

vec3 shade(vec2 uv)
{
    vec2 p = uv / SIZE;
    p.x = p.x + 0.5 * mod(floor(p.y), 2.0);
    vec2 b = step(vec2(0.08, 0.16), fract(p));
    return mix(vec3(0.85, 0.85, 0.80), vec3(0.70, 0.25, 0.15), b.x * b.y);
}
