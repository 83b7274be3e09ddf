// step, through a Heaviside helper function with an `in` parameter that tests
// x < 0 with a swapped-operand comparison (0.0 > x) in a ternary.
float heaviside(in float x)
{
    return 0.0 > x ? 0.0 : 1.0;
}

float shade(vec2 uv)
{
    return heaviside(uv.s);
}
