// triangle: piecewise by a ternary, falling on the first half of each period
// (1 - 2f) and rising on the second (2f - 1).
float shade(vec2 uv)
{
    float f = fract(2.0 * uv.s);
    return f < 0.5 ? 1.0 - 2.0 * f : 2.0 * f - 1.0;
}
