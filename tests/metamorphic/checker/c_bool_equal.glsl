// checker: two bools, "s in the first half of its period" and the same for t,
// compared with == (XNOR) and turned into a colour by a ternary.
float shade(vec2 uv)
{
    bool a = fract(uv.s) < 0.5;
    bool b = fract(uv.t) < 0.5;
    return a == b ? 1.0 : 0.0;
}
