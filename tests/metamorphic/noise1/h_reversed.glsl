// noise1: the layers summed finest first, in a loop that counts down, with the
// layer's parameters chosen by if/else on the counter.
float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = 0.0;
    for (int i = 2; i >= 0; i--) {
        if (i == 2) {
            n += 0.4 * gabor(2.9 * p + 7.3, 2.5, -0.9);
        } else if (i == 1) {
            n += 0.6 * gabor(1.7 * p + 3.1, 2.0, 2.1);
        } else {
            n += gabor(p, 1.5, 0.4);
        }
    }
    return saturate(0.15 * n + 0.5);
}
