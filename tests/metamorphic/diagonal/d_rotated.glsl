// diagonal: the stripes in a coordinate rotated by 45 degrees, u = (s + t) / sqrt 2,
// with the period scaled to match (2 sqrt 2 u = 2 (s + t)).
float shade(vec2 uv)
{
    float u = 0.70710678 * (uv.s + uv.t);
    return step(fract(2.82842712 * u), 0.5);
}
