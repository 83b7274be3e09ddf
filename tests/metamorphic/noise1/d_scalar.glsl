// noise1: scalar code: the point's coordinates are separate floats and each
// layer's point is built with a vec2 constructor; clamp instead of saturate.
float shade(vec2 uv)
{
    float x = 2.0 * uv.x;
    float y = 2.0 * uv.y;
    float g1 = gabor(vec2(x, y), 1.5, 0.4);
    float g2 = gabor(vec2(1.7 * x + 3.1, 1.7 * y + 3.1), 2.0, 2.1);
    float g3 = gabor(vec2(2.9 * x + 7.3, 2.9 * y + 7.3), 2.5, -0.9);
    return clamp(0.5 + 0.15 * (g1 + 0.6 * g2 + 0.4 * g3), 0.0, 1.0);
}
