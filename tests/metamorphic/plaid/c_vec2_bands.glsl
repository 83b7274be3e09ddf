// plaid: vec2 code: both band masks at once from step(0.4, fract(3 uv)), then a
// sum weighted by their components.
vec3 shade(vec2 uv)
{
    vec2 band = 1.0 - step(vec2(0.4), fract(3.0 * uv));
    return vec3(0.15, 0.25, 0.20) + band.x * vec3(0.50, 0.10, 0.05)
         + band.y * vec3(0.30, 0.35, 0.05);
}
