// stripes: step with the roles swapped, step(fract(4t), 0.3), 1 where the phase
// is <= 0.3 (the two differ only on the stripe edges).
float shade(vec2 uv)
{
    return step(fract(4.0 * uv.t), 0.3);
}
