// diagonal: the diagonal coordinate as dot(uv, (2, 2)) and the stripe test as a
// ternary.
float shade(vec2 uv)
{
    float d = dot(uv, vec2(2.0));
    return fract(d) < 0.5 ? 1.0 : 0.0;
}
