// perlin: improved Perlin noise (Perlin 2002: permutation-table hashing,
// gradient lattice, quintic fade), 4 octaves of fBm, mapped to grey.  The
// pnoise call is one source site; band-limiting it fades each octave towards
// the noise's mean (0) as that octave's footprint approaches its wavelength,
// so the fBm loop loses its finest octaves first.  Candidates: pnoise and the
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
