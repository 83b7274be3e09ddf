// pulse: the second half of each unit period white, as a ternary on
// fract(s) < 0.5 that picks black.
float shade(vec2 uv)
{
    return fract(uv.s) < 0.5 ? 0.0 : 1.0;
}
