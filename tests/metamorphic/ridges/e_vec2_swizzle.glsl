// ridges: fract of the whole vec2 uv, then the s component by swizzle (the t
// sawtooth is computed and thrown away).
float shade(vec2 uv)
{
    vec2 f = fract(uv);
    return f.s;
}
