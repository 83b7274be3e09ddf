// softstripe: soft-edged stripes along s, two per texture unit: full between
// phases 0.3 and 0.7 with smoothstep ramps 0.1 wide on both sides, written as
// a rising minus a falling smoothstep.
float shade(vec2 uv)
{
    float f = fract(2.0 * uv.s);
    return smoothstep(0.2, 0.3, f) - smoothstep(0.7, 0.8, f);
}
