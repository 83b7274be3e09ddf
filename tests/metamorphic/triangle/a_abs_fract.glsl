// triangle: a triangle wave along s, two periods per texture unit, 1 at the
// period boundaries and 0 in the middle: |2 fract(2s) - 1|.
float shade(vec2 uv)
{
    return abs(2.0 * fract(2.0 * uv.s) - 1.0);
}
