// checkerboard: XOR of the two axes' parities as != on bools: floor(x) is even
// where fract(x / 2) < 0.5.
float shade(vec2 uv)
{
    bool even_s = fract(0.5 * uv.s) < 0.5;
    bool even_t = fract(0.5 * uv.t) < 0.5;
    return even_s != even_t ? 1.0 : 0.0;
}
