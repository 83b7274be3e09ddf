// softstripe: by symmetry about the stripe centre: one ramp of the distance
// |f - 0.5|, 1 - smoothstep(0.2, 0.3, d).
float shade(vec2 uv)
{
    float d = abs(fract(2.0 * uv.s) - 0.5);
    return 1.0 - smoothstep(0.2, 0.3, d);
}
