// zigzag: the triangle wave by if/else on the half of the s period, then an
// early return on the dark half of the stripe.
float shade(vec2 uv)
{
    float f = fract(uv.s);
    float h;
    if (f < 0.5)
        h = 1.0 - 2.0 * f;
    else
        h = 2.0 * f - 1.0;
    float z = fract(3.0 * uv.t + h);
    if (z >= 0.5)
        return 0.0;
    return 1.0;
}
