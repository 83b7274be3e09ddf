// stripes: the duty-cycle test as a ternary, fract(4t) < 0.3 ? 1 : 0.
float shade(vec2 uv)
{
    return fract(uv.t * 4.0) < 0.3 ? 1.0 : 0.0;
}
