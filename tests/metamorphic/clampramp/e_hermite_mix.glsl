// clampramp: the clamp as mix(lo, hi, t) of a clamped parameter, and
// smoothstep written out as t^2 (3 - 2t) (valid: the clamped value is in [0, 1]).
float shade(vec2 uv)
{
    float x = 2.0 * abs(fract(4.0 * uv.s) - 0.5);
    float c = mix(0.2, 0.8, clamp((x - 0.2) / 0.6, 0.0, 1.0));
    return c * c * (3.0 - 2.0 * c);
}
