// Tiled rings: a checkerboard of cells, each holding rings that drift outwards with time.
// A Shadertoy Image-tab shader, as it would be pasted from the site.
#define CELLS 6.0
#define RINGS 5.0

void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = fragCoord / iResolution.y;
    vec2 cell = floor(uv * CELLS);
    vec2 p = fract(uv * CELLS) - 0.5;
    float rings = step(0.5, fract(length(p) * RINGS * 2.0 - 0.25 * iTime));
    float checker = mod(cell.x + cell.y, 2.0);
    vec3 gold = vec3(0.95, 0.75, 0.35), ink = vec3(0.12, 0.22, 0.42);
    fragColor = vec4(mix(gold, ink, abs(rings - checker)), 1.0);
}
