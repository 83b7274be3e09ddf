// noise1: superimposed noise.  Three Gabor noises (Lagae et al. 2009: sparse
// convolution of Gabor kernels at random impulses, unit variance), each with
// its own frequency, orientation and shift, summed with falling amplitudes
// and mapped to grey.  Candidates: the three gabor calls (whose band-limited
// rule is the exact Gaussian filter: a Gabor kernel again) and the saturate.
float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = gabor(p, 1.5, 0.4)
            + 0.6 * gabor(1.7 * p + 3.1, 2.0, 2.1)
            + 0.4 * gabor(2.9 * p + 7.3, 2.5, -0.9);
    return saturate(0.5 + 0.15 * n);
}
