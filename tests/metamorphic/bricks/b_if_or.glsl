// bricks: the mortar test as an if with || and early returns of the two
// colours; scalar brick coordinates.
vec3 shade(vec2 uv)
{
    float y = 4.0 * uv.t;
    float x = 2.0 * uv.s + 0.5 * mod(floor(y), 2.0);
    if (fract(x) < 0.08 || fract(y) < 0.16)
        return vec3(0.85, 0.85, 0.80);
    return vec3(0.70, 0.25, 0.15);
}
