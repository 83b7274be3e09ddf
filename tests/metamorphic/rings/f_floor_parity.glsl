// rings: the parity of the half-ring index, floor(2r) - 2 floor(r): 1 on the
// outer half of each ring.
float shade(vec2 uv)
{
    float r = 3.0 * length(uv);
    return floor(2.0 * r) - 2.0 * floor(r);
}
