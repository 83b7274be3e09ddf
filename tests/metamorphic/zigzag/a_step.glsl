// zigzag: chevron stripes: stripes along t (three per texture unit) displaced
// by a triangle wave of s, white on the first half of each period:
// 1 - step(0.5, fract(3t + |2 fract(s) - 1|)).
float shade(vec2 uv)
{
    float z = 3.0 * uv.t + abs(2.0 * fract(uv.s) - 1.0);
    return 1.0 - step(0.5, fract(z));
}
