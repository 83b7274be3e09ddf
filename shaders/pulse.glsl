// pulse: black-and-white stripes along s, one period per texture unit:
// floor(s + 0.5) - floor(s) is 0 on [k, k + 0.5) and 1 on [k + 0.5, k + 1).
// One band-limiting candidate: the pulse train, recognized as one piecewise
// subprogram of s (its two floors inside it), band-limited exactly.
float shade(vec2 uv)
{
    return floor(uv.s + 0.5) - floor(uv.s);
}
