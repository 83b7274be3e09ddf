// circles2: the two nested ifs merged into one condition with &&, and the
// loops counting from 0 with the neighbour offset i - 1.
const float CELLS = 3.0;

vec3 shade(vec2 uv)
{
    vec2 p = uv * CELLS;
    vec2 base = floor(p);
    vec3 color = vec3(0.12, 0.12, 0.16);
    float top = -1.0;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            vec2 cell = base + vec2(float(i) - 1.0, float(j) - 1.0);
            float phase = cell.x * 1.7 + cell.y * 2.3;
            vec2 centre = cell + 0.5 + 0.35 * vec2(sin(phase), cos(1.3 * phase));
            float radius = 0.6 + 0.25 * sin(0.7 * phase);
            float height = fract(0.618 * phase);
            vec2 d = p - centre;
            if (dot(d, d) < radius * radius && height > top) {
                top = height;
                color = vec3(0.55 + 0.45 * sin(phase), 0.55 + 0.45 * cos(0.9 * phase), 0.7);
            }
        }
    }
    return color;
}
