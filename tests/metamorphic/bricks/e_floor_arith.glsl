// bricks: floor arithmetic only: the row parity as r - 2 floor(r / 2), the
// position inside the brick as x - floor(x), the blend written out.
vec3 shade(vec2 uv)
{
    float y = 4.0 * uv.t;
    float row = floor(y);
    float x = 2.0 * uv.s + 0.5 * (row - 2.0 * floor(row / 2.0));
    float fx = x - floor(x);
    float fy = y - row;
    float brick = step(0.08, fx) * step(0.16, fy);
    vec3 mortar = vec3(0.85, 0.85, 0.80);
    return mortar + (vec3(0.70, 0.25, 0.15) - mortar) * brick;
}
