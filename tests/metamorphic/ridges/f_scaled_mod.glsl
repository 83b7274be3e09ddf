// ridges: the sawtooth from a sawtooth of twice the amplitude,
// mod(2s, 2) / 2 = fract(s) (scaling by two is exact in floating point).
float shade(vec2 uv)
{
    return 0.5 * mod(2.0 * uv.s, 2.0);
}
