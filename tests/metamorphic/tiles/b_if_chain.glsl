// tiles: an if chain with early returns: grout first (|| of four edge tests),
// then the tone by the tile parity.
vec3 shade(vec2 uv)
{
    float x = 2.0 * uv.s;
    float y = 2.0 * uv.t;
    float fx = fract(x);
    float fy = fract(y);
    if (fx < 0.05 || fx > 0.95 || fy < 0.05 || fy > 0.95)
        return vec3(0.45, 0.43, 0.40);
    if (mod(floor(x) + floor(y), 2.0) < 0.5)
        return vec3(0.90, 0.88, 0.80);
    return vec3(0.20, 0.30, 0.55);
}
