// checker: XNOR as arithmetic on +-1 values: (2a - 1)(2b - 1) is +1 where the
// halves agree, with a, b from HLSL frac and mod of s and t by one period.
float shade(vec2 uv)
{
    float a = step(0.5, frac(uv.s));
    float b = step(0.5, mod(uv.t, 1.0));
    return 0.5 + 0.5 * (2.0 * a - 1.0) * (2.0 * b - 1.0);
}
