// stripes: in texture units: mod(t, 0.25) against the stripe width 0.075
// instead of the phase against the duty cycle.
float shade(vec2 uv)
{
    return mod(uv.t, 0.25) < 0.075 ? 1.0 : 0.0;
}
