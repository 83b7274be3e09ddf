// rings: the radius as sqrt(dot(uv, uv)) and the ring test as a ternary that
// picks black on the inner half.
float shade(vec2 uv)
{
    float r = 3.0 * sqrt(dot(uv, uv));
    return fract(r) < 0.5 ? 0.0 : 1.0;
}
