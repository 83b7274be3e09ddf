// rings: HLSL frac and saturate(sign(...)) as the step: sign(frac(r) - 0.5) is 1
// on the outer half and -1 on the inner.
float shade(vec2 uv)
{
    return saturate(sign(frac(3.0 * length(uv)) - 0.5));
}
