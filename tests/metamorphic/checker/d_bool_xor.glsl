// checker: XOR of the second-half tests with != on bools, black where they
// differ, with the comparisons written constant-first.
float shade(vec2 uv)
{
    return (0.5 <= fract(uv.s)) != (0.5 <= fract(uv.t)) ? 0.0 : 1.0;
}
