// pulse: a window around the centre of the white half, |fract(s) - 0.75| <= 0.25,
// spelled as step(abs(...), 0.25).
float shade(vec2 uv)
{
    return step(abs(fract(uv.s) - 0.75), 0.25);
}
