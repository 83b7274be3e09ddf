// noise1: each Gabor layer through a helper function taking the point, its
// scale and shift and the noise's frequency and orientation as `in` parameters.
float layer(in vec2 p, in float scale, in float shift, in float frequency, in float orientation)
{
    return gabor(scale * p + shift, frequency, orientation);
}

float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = layer(p, 1.0, 0.0, 1.5, 0.4)
            + 0.6 * layer(p, 1.7, 3.1, 2.0, 2.1)
            + 0.4 * layer(p, 2.9, 7.3, 2.5, -0.9);
    return saturate(0.5 + 0.15 * n);
}
