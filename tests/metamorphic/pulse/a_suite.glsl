// pulse: black-and-white stripes along s, one period per texture unit:
// floor(s + 0.5) - floor(s) is 1 on [k, k + 0.5) and 0 on [k + 0.5, k + 1).
// Two band-limiting candidates, the two floors.
float shade(vec2 uv)
{
    return floor(uv.s + 0.5) - floor(uv.s);
}
