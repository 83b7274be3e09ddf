// pulse: the stripes as an if with an early return on the black half
// (fract(s) < 0.5), braces and all.
float shade(vec2 uv)
{
    float f = fract(uv.s);
    if (f < 0.5) {
        return 0.0;
    }
    return 1.0;
}
