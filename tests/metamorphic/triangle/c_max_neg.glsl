// triangle: abs written as max(x, -x), as in code that avoids the builtin.
float shade(vec2 uv)
{
    float x = 2.0 * fract(2.0 * uv.s) - 1.0;
    return max(x, -x);
}
