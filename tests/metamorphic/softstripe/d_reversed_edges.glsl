// softstripe: the symmetric form with reversed smoothstep edges,
// smoothstep(0.3, 0.2, d), which is 1 - smoothstep(0.2, 0.3, d).
float shade(vec2 uv)
{
    return smoothstep(0.3, 0.2, abs(fract(2.0 * uv.s) - 0.5));
}
