// ridges: a sawtooth ramp along s, fract(s), rising from 0 to 1 across each
// texture unit then dropping back.  One band-limiting candidate, the fract.
float shade(vec2 uv)
{
    return fract(uv.s);
}
