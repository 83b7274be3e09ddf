// plaid: a two-colour plaid: bands along s and along t, three per texture unit
// and 40% of the period wide, each adding its colour to a dark green base
// (the crossings get both): 0/1 bands from 1 - step(0.4, fract(3x)).
vec3 shade(vec2 uv)
{
    float a = 1.0 - step(0.4, fract(3.0 * uv.s));
    float b = 1.0 - step(0.4, fract(3.0 * uv.t));
    return vec3(0.15, 0.25, 0.20) + a * vec3(0.50, 0.10, 0.05) + b * vec3(0.30, 0.35, 0.05);
}
