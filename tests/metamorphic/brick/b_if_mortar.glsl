// brick: the mortar test as an if with || and an early return of the mortar
// colour, instead of a product of steps and a mix.
const float MORTAR = 0.05;

vec3 shade(vec2 uv)
{
    float t = 2.0 * uv.t;
    float row = floor(t);
    float s = uv.s + 0.5 * mod(row, 2.0);
    float fs = fract(s);
    float ft = fract(t);
    if (fs < MORTAR || fs > 1.0 - MORTAR || ft < 2.0 * MORTAR || ft > 1.0 - 2.0 * MORTAR)
        return vec3(0.74, 0.72, 0.68);
    float tone = pnoise(vec2(0.37 * floor(s) + 0.5, 0.61 * row + 0.5));
    return vec3(0.62, 0.22, 0.13) * (0.85 + 0.5 * tone) + 0.04 * pnoise(8.0 * uv);
}
