// plaid: each band as floor(x) - floor(x - 0.4), 1 where fract(x) < 0.4, on a
// vec2 of both coordinates.
vec3 shade(vec2 uv)
{
    vec2 x = 3.0 * uv;
    vec2 band = floor(x) - floor(x - 0.4);
    return vec3(0.15, 0.25, 0.20) + band.x * vec3(0.50, 0.10, 0.05)
         + band.y * vec3(0.30, 0.35, 0.05);
}
