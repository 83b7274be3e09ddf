// plaid: nested mixes of the colour with and without each band's colour, the
// masks from ternaries with swapped comparisons.
vec3 shade(vec2 uv)
{
    float a = 0.4 > fract(uv.s * 3.0) ? 1.0 : 0.0;
    float b = 0.4 > fract(uv.t * 3.0) ? 1.0 : 0.0;
    vec3 c = vec3(0.15, 0.25, 0.20);
    c = mix(c, c + vec3(0.50, 0.10, 0.05), a);
    return mix(c, c + vec3(0.30, 0.35, 0.05), b);
}
