// step, HLSL style: ceil(s) is <= 0 for s <= 0 and >= 1 for s > 0, so
// saturate(ceil(s)) is the unit step (only s = 0 itself differs).
float shade(vec2 uv)
{
    return saturate(ceil(uv.s));
}
