// noise2: colour-mapped noise.  Three octaves of Perlin noise (an fBm loop:
// each octave doubles the frequency and halves the amplitude) give t in
// [0, 1], mapped through a blue-yellow-red colour ramp made of two
// smoothsteps.  Candidates: the pnoise call (one source site, blurred per
// octave with that octave's width), the saturate and the two smoothsteps, and
// the colour ramp as one piecewise function of the noise (beside them: the
// noise is itself band-limited, so the ramp's exact blur is an approximation).
vec3 shade(vec2 uv)
{
    vec2 p = 1.5 * uv;
    float n = 0.0;
    float amp = 0.6;
    for (int i = 0; i < 3; i++) {
        n += amp * pnoise(p);
        p = 2.0 * p + vec2(7.0, 3.0);
        amp *= 0.5;
    }
    float t = saturate(0.5 + n);
    vec3 deep = vec3(0.10, 0.20, 0.50);
    vec3 sand = vec3(0.90, 0.80, 0.35);
    vec3 rust = vec3(0.75, 0.20, 0.10);
    vec3 c = mix(deep, sand, smoothstep(0.35, 0.50, t));
    return mix(c, rust, smoothstep(0.55, 0.70, t));
}
