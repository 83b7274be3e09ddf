// circles2: scalar code: cell indices, centres and offsets as separate x and y
// floats, the squared distance written out, and the height as x - floor(x).
vec3 shade(vec2 uv)
{
    float px = 3.0 * uv.x;
    float py = 3.0 * uv.y;
    float bx = floor(px);
    float by = floor(py);
    vec3 color = vec3(0.12, 0.12, 0.16);
    float top = -1.0;
    for (int i = -1; i <= 1; i++) {
        for (int j = -1; j <= 1; j++) {
            float cx = bx + float(i);
            float cy = by + float(j);
            float phase = cx * 1.7 + cy * 2.3;
            float dx = px - (cx + 0.5 + 0.35 * sin(phase));
            float dy = py - (cy + 0.5 + 0.35 * cos(1.3 * phase));
            float radius = 0.6 + 0.25 * sin(0.7 * phase);
            float h = 0.618 * phase;
            float height = h - floor(h);
            if (dx * dx + dy * dy < radius * radius) {
                if (height > top) {
                    top = height;
                    color = vec3(0.55 + 0.45 * sin(phase), 0.55 + 0.45 * cos(0.9 * phase), 0.7);
                }
            }
        }
    }
    return color;
}
