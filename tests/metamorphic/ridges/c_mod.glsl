// ridges: the sawtooth as mod(s, 1.0), the remainder of s by one period.
float shade(vec2 uv)
{
    return mod(uv.s, 1.0);
}
