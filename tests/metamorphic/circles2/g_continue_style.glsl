// circles2: an outside test that skips the rest of the iteration with an
// if/else (the language has no continue), the phase from a dot product, and
// HLSL frac.
vec3 shade(vec2 uv)
{
    vec2 p = 3.0 * uv;
    vec2 base = floor(p);
    vec3 color = vec3(0.12, 0.12, 0.16);
    float top = -1.0;
    for (int i = -1; i <= 1; i++) {
        for (int j = -1; j <= 1; j++) {
            vec2 cell = base + vec2(i, j);
            float phase = dot(cell, vec2(1.7, 2.3));
            vec2 d = p - cell - 0.5 - 0.35 * vec2(sin(phase), cos(1.3 * phase));
            float radius = 0.6 + 0.25 * sin(0.7 * phase);
            if (dot(d, d) >= radius * radius) {
                // outside this disc: nothing to do
            } else {
                float height = frac(0.618 * phase);
                if (height > top) {
                    top = height;
                    color = vec3(0.55 + 0.45 * sin(phase), 0.55 + 0.45 * cos(0.9 * phase), 0.7);
                }
            }
        }
    }
    return color;
}
