// pulse: a square wave from the sign of a sine: sin(2 pi s) < 0 on the second
// half of each period, so 0.5 - 0.5 sign(sin(2 pi s)) is the pulse train.
const float TWO_PI = 6.28318530718;

float shade(vec2 uv)
{
    return 0.5 - 0.5 * sign(sin(TWO_PI * uv.s));
}
