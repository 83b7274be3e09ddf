// stripes: an if with an early return on the dark part (fract(4t) >= 0.3).
float shade(vec2 uv)
{
    float phase = fract(4.0 * uv.t);
    if (phase >= 0.3)
        return 0.0;
    return 1.0;
}
