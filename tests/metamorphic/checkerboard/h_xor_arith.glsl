// checkerboard: XOR written arithmetically on the 0/1 parities, a + b - 2ab,
// with the parities from x - 2 floor(x / 2) (floor-only arithmetic).
float parity(in float x)
{
    float k = floor(x);
    return k - 2.0 * floor(0.5 * k);
}

float shade(vec2 uv)
{
    float a = parity(uv.s);
    float b = parity(uv.t);
    return a + b - 2.0 * a * b;
}
