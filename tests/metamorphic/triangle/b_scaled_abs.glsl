// triangle: the same wave as twice the distance of the phase from 0.5,
// 2 |fract(2s) - 0.5|.
float shade(vec2 uv)
{
    return 2.0 * abs(fract(2.0 * uv.s) - 0.5);
}
