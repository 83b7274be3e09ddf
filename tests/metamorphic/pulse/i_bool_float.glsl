// pulse: a bool converted to float, float(fract(s) >= 0.5), through a helper
// function with an `in` parameter.
float second_half(in float x)
{
    return float(fract(x) >= 0.5);
}

float shade(vec2 uv)
{
    return second_half(uv.s);
}
