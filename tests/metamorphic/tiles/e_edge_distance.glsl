// tiles: the distance to the nearest tile edge, min over both axes of
// min(f, 1 - f), against the grout half-width; the blend written out.
vec3 shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    vec2 f = p - floor(p);
    vec2 e = min(f, 1.0 - f);
    float inside = step(0.05, min(e.x, e.y));
    vec2 cell = floor(p);
    float odd = cell.x + cell.y - 2.0 * floor(0.5 * (cell.x + cell.y));
    vec3 light = vec3(0.90, 0.88, 0.80);
    vec3 tile = light + (vec3(0.20, 0.30, 0.55) - light) * odd;
    vec3 g = vec3(0.45, 0.43, 0.40);
    return g + (tile - g) * inside;
}
