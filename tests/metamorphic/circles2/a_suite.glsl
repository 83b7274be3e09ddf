// circles2: overlapping coloured discs, in the spirit of Dorn et al. 2015.
// Every cell of a grid (CELLS per texture unit) holds one disc whose centre,
// radius, colour and stacking height vary smoothly with the cell index; a
// pixel shows the top-most disc covering it, found by looping over the 3x3
// neighbouring cells with conditionals.  Band-limiting candidates: the floor
// of the cell index, the sines and cosines of the disc parameters, the fract
// of the height, and the two comparisons that pick the disc.
const float CELLS = 3.0;

vec3 shade(vec2 uv)
{
    vec2 p = uv * CELLS;
    vec2 base = floor(p);
    vec3 color = vec3(0.12, 0.12, 0.16);
    float top = -1.0;
    for (int i = -1; i <= 1; i++) {
        for (int j = -1; j <= 1; j++) {
            vec2 cell = base + vec2(float(i), float(j));
            float phase = cell.x * 1.7 + cell.y * 2.3;
            vec2 centre = cell + 0.5 + 0.35 * vec2(sin(phase), cos(1.3 * phase));
            float radius = 0.6 + 0.25 * sin(0.7 * phase);
            float height = fract(0.618 * phase);
            vec2 d = p - centre;
            if (dot(d, d) < radius * radius) {
                if (height > top) {
                    top = height;
                    color = vec3(0.55 + 0.45 * sin(phase), 0.55 + 0.45 * cos(0.9 * phase), 0.7);
                }
            }
        }
    }
    return color;
}
