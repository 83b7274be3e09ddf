// brick: vec2 code: the brick coordinate p = uv / (BW, BH) with the row offset
// added to p.x in place, vec2 floor/fract, and one vec2 pair of steps.
const vec2 BRICK = vec2(1.0, 0.5);
const vec2 JOINT = vec2(0.05, 0.1);

vec3 shade(vec2 uv)
{
    vec2 p = uv / BRICK;
    p.x += 0.5 * mod(floor(p.y), 2.0);
    vec2 cell = floor(p);
    vec2 f = fract(p);
    vec2 in2 = step(JOINT, f) * step(f, 1.0 - JOINT);
    float tone = pnoise(cell * vec2(0.37, 0.61) + 0.5);
    vec3 brick = vec3(0.62, 0.22, 0.13) * (0.85 + 0.5 * tone) + 0.04 * pnoise(8.0 * uv);
    return mix(vec3(0.74, 0.72, 0.68), brick, in2.x * in2.y);
}
