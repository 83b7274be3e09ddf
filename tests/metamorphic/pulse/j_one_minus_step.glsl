// pulse: one minus the complementary stripes step(fract(s), 0.5) (1 where
// fract(s) <= 0.5), the spelling of the Generality issue turned around.
float shade(vec2 uv)
{
    return 1.0 - step(fract(uv.s), 0.5);
}
