// triangle: abs as the square root of the square, sqrt(x * x).
float shade(vec2 uv)
{
    float x = 2.0 * fract(2.0 * uv.s) - 1.0;
    return sqrt(x * x);
}
