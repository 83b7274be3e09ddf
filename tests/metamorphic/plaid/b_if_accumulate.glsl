// plaid: an accumulating colour with one if per band adding its colour.
vec3 shade(vec2 uv)
{
    vec3 c = vec3(0.15, 0.25, 0.20);
    if (fract(3.0 * uv.s) < 0.4)
        c += vec3(0.50, 0.10, 0.05);
    if (fract(3.0 * uv.t) < 0.4)
        c += vec3(0.30, 0.35, 0.05);
    return c;
}
