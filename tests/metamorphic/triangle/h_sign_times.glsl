// triangle: abs as x * sign(x), with the phase from HLSL frac and the scaled
// coordinate on a vec2 (the t part unused).
float shade(vec2 uv)
{
    vec2 f = frac(uv * 2.0);
    float x = 2.0 * f.x - 1.0;
    return x * sign(x);
}
