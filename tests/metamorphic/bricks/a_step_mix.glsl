// bricks: red bricks 0.5 x 0.25 texture units in rows offset by half a brick,
// with mortar joints 0.04 wide along each brick's left and bottom edges:
// a product of steps picks brick or mortar colour through mix.
vec3 shade(vec2 uv)
{
    vec2 p = vec2(2.0 * uv.s, 4.0 * uv.t);
    p.x += 0.5 * mod(floor(p.y), 2.0);
    vec2 f = fract(p);
    float brick = step(0.08, f.x) * step(0.16, f.y);
    return mix(vec3(0.85, 0.85, 0.80), vec3(0.70, 0.25, 0.15), brick);
}
