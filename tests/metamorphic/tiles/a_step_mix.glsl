// tiles: square tiles of 0.5 texture units in two alternating tones (cream and
// blue, by the parity of the tile index) with grey grout 0.05 wide around each
// tile (0.1 of the tile on each edge pair): steps and mixes.
vec3 shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    vec2 cell = floor(p);
    vec2 f = fract(p);
    vec3 tile = mix(vec3(0.90, 0.88, 0.80), vec3(0.20, 0.30, 0.55), mod(cell.x + cell.y, 2.0));
    vec2 g = step(vec2(0.05), f) * step(f, vec2(0.95));
    return mix(vec3(0.45, 0.43, 0.40), tile, g.x * g.y);
}
