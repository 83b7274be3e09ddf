// ridges: fract through trunc, which rounds towards zero: s - trunc(s) is the
// fraction for s >= 0 and needs + 1 for negative s (negative integers give 1
// instead of 0: a measure-zero set).
float shade(vec2 uv)
{
    float f = uv.s - trunc(uv.s);
    return uv.s < 0.0 ? f + 1.0 : f;
}
