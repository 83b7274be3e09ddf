// checkerboard: unit squares, period 2 in s and t, white where floor(s) +
// floor(t) is odd: the textbook mod(floor(s) + floor(t), 2).
float shade(vec2 uv)
{
    return mod(floor(uv.s) + floor(uv.t), 2.0);
}
