// pulse: floor(2s) - 2 floor(s) is 0 on the first half of each period and 1 on
// the second (the parity of the half-period index): the pulse itself.
float shade(vec2 uv)
{
    float half_index = floor(2.0 * uv.s);
    return half_index - 2.0 * floor(uv.s);
}
