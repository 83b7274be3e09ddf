// triangle: one minus twice the distance of 2s to the nearest integer,
// 1 - 2 min(f, 1 - f), in a helper with an `in` parameter.
float tri(in float x)
{
    float f = fract(x);
    return 1.0 - 2.0 * min(f, 1.0 - f);
}

float shade(vec2 uv)
{
    return tri(2.0 * uv.s);
}
