// bricks: a bool for "in a joint" and a ternary on colours, with the row
// offset from fract(row / 2) (0 or 0.5 for an integer row).
const vec3 MORTAR = vec3(0.85, 0.85, 0.80);
const vec3 BRICK = vec3(0.70, 0.25, 0.15);

vec3 shade(vec2 uv)
{
    float row = floor(4.0 * uv.t);
    vec2 f = fract(vec2(2.0 * uv.s + fract(0.5 * row), 4.0 * uv.t));
    bool joint = f.x < 0.08 || f.y < 0.16;
    return joint ? MORTAR : BRICK;
}
