// pulse: stripes along s, white on the second half of each unit period (where
// floor(s + 0.5) - floor(s) = 1), spelled step(0.5, fract(s)).
float shade(vec2 uv)
{
    return step(0.5, fract(uv.s));
}
