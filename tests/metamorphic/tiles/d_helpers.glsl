// tiles: helpers: the tone of a tile from its index and a grout mask
// from the position inside it, each with `in` parameters.
vec3 tone(in vec2 cell)
{
    float odd = fract(0.5 * (cell.x + cell.y)) * 2.0;
    return mix(vec3(0.90, 0.88, 0.80), vec3(0.20, 0.30, 0.55), odd);
}

float grout(in vec2 f)
{
    vec2 inside = step(0.05, f) - step(0.95, f);
    return 1.0 - inside.x * inside.y;
}

vec3 shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    return mix(tone(floor(p)), vec3(0.45, 0.43, 0.40), grout(fract(p)));
}
