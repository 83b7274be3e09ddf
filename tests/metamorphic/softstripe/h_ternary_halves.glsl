// softstripe: a ternary choosing the rising ramp on the first half of the
// period and the falling one on the second.
float shade(vec2 uv)
{
    float f = fract(2.0 * uv.s);
    return f < 0.5 ? smoothstep(0.2, 0.3, f) : 1.0 - smoothstep(0.7, 0.8, f);
}
