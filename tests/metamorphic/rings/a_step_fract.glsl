// rings: concentric rings about the texture origin, three per texture unit of
// radius, white on the outer half of each: step(0.5, fract(3 |uv|)).
float shade(vec2 uv)
{
    return step(0.5, fract(3.0 * length(uv)));
}
