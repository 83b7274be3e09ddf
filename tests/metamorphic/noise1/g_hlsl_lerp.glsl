// noise1: HLSL flavour: the grey mapping 0.5 + 0.15 n written as
// lerp(0.35, 0.65, 0.5 + 0.5 n), then saturate.
float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = gabor(p, 1.5, 0.4) + 0.6 * gabor(1.7 * p + 3.1, 2.0, 2.1)
            + 0.4 * gabor(2.9 * p + 7.3, 2.5, -0.9);
    return saturate(lerp(0.35, 0.65, 0.5 + 0.5 * n));
}
