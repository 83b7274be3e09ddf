// step, spelled as a ternary on a comparison: 1 where s >= 0, else 0
// (the suite's step(0.0, uv.s) written the way most shader authors write a test).
float shade(vec2 uv)
{
    return uv.s >= 0.0 ? 1.0 : 0.0;
}
