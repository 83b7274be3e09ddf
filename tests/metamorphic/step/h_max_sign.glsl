// step, as max(sign(s), 0): sign is -1, 0 or 1 and the max drops the negative
// side; the vec2 sign of uv is taken and its s component read by swizzle.
float shade(vec2 uv)
{
    vec2 sg = sign(uv);
    return max(sg.x, 0.0);
}
