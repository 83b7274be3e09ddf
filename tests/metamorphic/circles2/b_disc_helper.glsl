// circles2: a helper returns each cell's disc as vec4 (colour, height), with
// height -1 where the point is outside the disc, and the loop keeps the highest.
vec4 disc(in vec2 p, in vec2 cell)
{
    float phase = cell.x * 1.7 + cell.y * 2.3;
    vec2 centre = cell + 0.5 + 0.35 * vec2(sin(phase), cos(1.3 * phase));
    float radius = 0.6 + 0.25 * sin(0.7 * phase);
    vec2 d = p - centre;
    if (dot(d, d) >= radius * radius)
        return vec4(0.0, 0.0, 0.0, -1.0);
    return vec4(0.55 + 0.45 * sin(phase), 0.55 + 0.45 * cos(0.9 * phase), 0.7,
                fract(0.618 * phase));
}

vec3 shade(vec2 uv)
{
    vec2 p = uv * 3.0;
    vec2 base = floor(p);
    vec3 color = vec3(0.12, 0.12, 0.16);
    float top = -1.0;
    for (int i = -1; i <= 1; i++) {
        for (int j = -1; j <= 1; j++) {
            vec4 c = disc(p, base + vec2(float(i), float(j)));
            if (c.w > top) {
                top = c.w;
                color = c.xyz;
            }
        }
    }
    return color;
}
