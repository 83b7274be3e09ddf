// rings: distance() from the centre (named) and fract of the scaled radius
// compared with the operands swapped.
const vec2 CENTRE = vec2(0.0, 0.0);

float shade(vec2 uv)
{
    float r = distance(uv, CENTRE) * 3.0;
    return 0.5 <= fract(r) ? 1.0 : 0.0;
}
