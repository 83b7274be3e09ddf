// diagonal: a square wave from the sign of sin(4 pi (s + t)).
float shade(vec2 uv)
{
    return 0.5 + 0.5 * sign(sin(12.5663706144 * (uv.s + uv.t)));
}
