// zigzag: a triangle-wave helper tri(x) = 2 |fract(x) - 0.5| and a stripe
// helper using step with the roles swapped (1 where fract <= 0.5).
float tri(in float x)
{
    return 2.0 * abs(fract(x) - 0.5);
}

float stripe(in float x)
{
    return step(fract(x), 0.5);
}

float shade(vec2 uv)
{
    return stripe(3.0 * uv.t + tri(uv.s));
}
