// circles2: the cover test as length(p - centre) < radius (the radius is
// positive) and the stacking test with swapped operands, top < height.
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
            if (length(p - centre) < radius) {
                if (top < height) {
                    top = height;
                    color = vec3(0.55 + 0.45 * sin(phase), 0.55 + 0.45 * cos(0.9 * phase), 0.7);
                }
            }
        }
    }
    return color;
}
