// diagonal: stripes along the diagonal s + t, two periods per unit of s + t,
// white on the first half of each period: 1 - step(0.5, fract(2 (s + t))).
float shade(vec2 uv)
{
    return 1.0 - step(0.5, fract(2.0 * (uv.s + uv.t)));
}
