// ridges: the sawtooth fract(s), written out as s - floor(s) (the definition
// of fract, as in code that avoids the builtin).
float shade(vec2 uv)
{
    return uv.s - floor(uv.s);
}
