// ridges: the sawtooth fract(s) in HLSL spelling (frac), on a copy of the
// coordinate in a local variable.
float shade(vec2 uv)
{
    float x = uv.x;
    return frac(x);
}
