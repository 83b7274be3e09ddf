// brick: staggered bricks with mortar lines.  Rows of height BH are shifted by
// half a brick every other row (mod); fract gives the position inside a brick,
// steps cut the mortar lines, and the brick colour varies per brick (Perlin
// noise of the brick index) and within it (fine noise).  Candidates: floor,
// mod, fracts, the four steps, the noises, and two piecewise subprograms: the
// staggered mortar pattern (exact: the row parity is discrete) and the whole
// colour (of the noises, so its inner nodes stay candidates too).
const float BW = 1.0;
const float BH = 0.5;
const float MORTAR = 0.05;

vec3 shade(vec2 uv)
{
    float t = uv.t / BH;
    float row = floor(t);
    float s = uv.s / BW + 0.5 * mod(row, 2.0);
    float column = floor(s);
    float fs = fract(s);
    float ft = fract(t);
    float inside = step(MORTAR, fs) * step(fs, 1.0 - MORTAR)
                 * step(2.0 * MORTAR, ft) * step(ft, 1.0 - 2.0 * MORTAR);
    float tone = pnoise(vec2(0.37 * column + 0.5, 0.61 * row + 0.5));
    vec3 brick = vec3(0.62, 0.22, 0.13) * (0.85 + 0.5 * tone) + 0.04 * pnoise(8.0 * uv);
    vec3 mortar = vec3(0.74, 0.72, 0.68);
    return mix(mortar, brick, inside);
}
