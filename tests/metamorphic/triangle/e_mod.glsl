// triangle: from a sawtooth of period 2 in the scaled coordinate,
// |mod(4s, 2) - 1| (mod(4s, 2) = 2 fract(2s)).
float shade(vec2 uv)
{
    return abs(mod(4.0 * uv.s, 2.0) - 1.0);
}
