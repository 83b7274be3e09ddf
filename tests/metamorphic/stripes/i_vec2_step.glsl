// stripes: vec2 code, the step taken of fract(4 uv) for both axes and the t
// component kept by swizzle.
float shade(vec2 uv)
{
    vec2 white = step(fract(uv * 4.0), vec2(0.3));
    return white.y;
}
