// zigzag: the stripes as a square wave from the sign of sin(2 pi z), positive
// on the first half of each period.
const float TWO_PI = 6.28318530718;

float shade(vec2 uv)
{
    float z = 3.0 * uv.t + abs(2.0 * fract(uv.s) - 1.0);
    return 0.5 + 0.5 * sign(sin(TWO_PI * z));
}
