// checkerboard: sin(pi x) is positive on even unit intervals, so the product of
// the two sines is negative exactly on the white squares.
const float PI = 3.14159265359;

float shade(vec2 uv)
{
    return 0.5 - 0.5 * sign(sin(PI * uv.s) * sin(PI * uv.t));
}
