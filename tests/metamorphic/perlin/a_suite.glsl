// perlin: improved Perlin noise (Perlin 2002: permutation-table hashing,
// gradient lattice, quintic fade), 4 octaves of fBm, mapped to grey.  The
// pnoise call is one source site; band-limiting it convolves each octave with
// that octave's footprint (exactly, bandlimit/noise.py), so the fBm loop
// fades towards the noise's mean (0) finest octave first.  Candidates: pnoise and the
// final saturate.
float shade(vec2 uv)
{
    vec2 p = 2.0 * uv;
    float n = 0.0;
    float amp = 0.5;
    for (int i = 0; i < 4; i++) {
        n += amp * pnoise(p);
        p = 2.0 * p + vec2(17.0, 31.0);  // shift each octave off the lattice of the last
        amp *= 0.5;
    }
    return saturate(0.5 + n);
}
