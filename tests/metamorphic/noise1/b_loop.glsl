// noise1: the three Gabor layers as a constant-bound loop, each iteration's
// scale, shift, frequency, orientation and amplitude picked by ternaries on the
// counter (no arrays in the language); the sum is mapped to grey by saturate.
float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = 0.0;
    for (int i = 0; i < 3; i++) {
        float scale = i == 0 ? 1.0 : (i == 1 ? 1.7 : 2.9);
        float shift = i == 0 ? 0.0 : (i == 1 ? 3.1 : 7.3);
        float orientation = i == 0 ? 0.4 : (i == 1 ? 2.1 : -0.9);
        float amp = i == 0 ? 1.0 : (i == 1 ? 0.6 : 0.4);
        n += amp * gabor(scale * p + shift, 1.5 + 0.5 * float(i), orientation);
    }
    return saturate(0.5 + 0.15 * n);
}
