// bricks: a helper returning the colour of a point given in brick units, with
// nested ifs; the caller computes the staggered brick coordinate.
vec3 brick_colour(in vec2 f)
{
    if (f.y >= 0.16) {
        if (f.x >= 0.08)
            return vec3(0.70, 0.25, 0.15);
    }
    return vec3(0.85, 0.85, 0.80);
}

vec3 shade(vec2 uv)
{
    float row = floor(4.0 * uv.t);
    float offset = mod(row, 2.0) == 1.0 ? 0.5 : 0.0;
    return brick_colour(fract(vec2(2.0 * uv.s + offset, 4.0 * uv.t)));
}
