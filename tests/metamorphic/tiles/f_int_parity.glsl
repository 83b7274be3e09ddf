// tiles: integer tile indices, the parity by int % 2 and a ternary, the grout
// by a bool of four comparisons written constant-first.
vec3 shade(vec2 uv)
{
    float x = 2.0 * uv.x;
    float y = 2.0 * uv.y;
    int k = int(floor(x)) + int(floor(y));
    vec3 tile = k % 2 == 0 ? vec3(0.90, 0.88, 0.80) : vec3(0.20, 0.30, 0.55);
    float fx = fract(x);
    float fy = fract(y);
    bool grout = 0.05 > fx || 0.95 < fx || 0.05 > fy || 0.95 < fy;
    return grout ? vec3(0.45, 0.43, 0.40) : tile;
}
