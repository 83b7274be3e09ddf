// checker: the sign of a product of sines, positive where sin(2 pi s) and
// sin(2 pi t) agree in sign (same halves of their periods).
const float TWO_PI = 6.28318530718;

float shade(vec2 uv)
{
    return 0.5 + 0.5 * sign(sin(TWO_PI * uv.s) * sin(TWO_PI * uv.t));
}
