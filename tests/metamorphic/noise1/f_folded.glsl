// noise1: the constants folded by hand: the layers' scales applied to uv
// directly (2 x 1.7 = 3.4, 2 x 2.9 = 5.8) and the grey mapping's 0.15 distributed
// over the amplitudes (0.15, 0.09, 0.06).
float shade(vec2 uv)
{
    return saturate(0.5 + 0.15 * gabor(2.0 * uv, 1.5, 0.4)
                        + 0.09 * gabor(3.4 * uv + 3.1, 2.0, 2.1)
                        + 0.06 * gabor(5.8 * uv + 7.3, 2.5, -0.9));
}
