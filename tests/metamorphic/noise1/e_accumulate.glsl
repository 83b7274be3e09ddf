// noise1: the sum accumulated with += and scaled in place with *=, then mapped
// to grey with min(max(...)) instead of saturate.
float shade(vec2 uv)
{
    vec2 p = uv * 2.0;
    float n = gabor(p, 1.5, 0.4);
    n += 0.6 * gabor(p * 1.7 + vec2(3.1), 2.0, 2.1);
    n += 0.4 * gabor(p * 2.9 + vec2(7.3), 2.5, -0.9);
    n *= 0.15;
    return min(max(n + 0.5, 0.0), 1.0);
}
