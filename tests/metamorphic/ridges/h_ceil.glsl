// ridges: fract through ceil, 1 - (ceil(s) - s); equal to fract(s) except at
// integer s, where it is 1 instead of 0.
float shade(vec2 uv)
{
    return 1.0 - (ceil(uv.s) - uv.s);
}
