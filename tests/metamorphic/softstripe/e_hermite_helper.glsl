// softstripe: smoothstep written out in a helper (clamped linear ramp, then
// t^2 (3 - 2t)) and the stripe as the difference of two ramps.
float hermite(in float a, in float b, in float x)
{
    float t = clamp((x - a) / (b - a), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

float shade(vec2 uv)
{
    float f = fract(2.0 * uv.s);
    return hermite(0.2, 0.3, f) - hermite(0.7, 0.8, f);
}
