// softstripe: the rising edge times one minus the falling edge (the ramps do
// not overlap, so the product equals the difference).
float shade(vec2 uv)
{
    float f = fract(2.0 * uv.s);
    return smoothstep(0.2, 0.3, f) * (1.0 - smoothstep(0.7, 0.8, f));
}
