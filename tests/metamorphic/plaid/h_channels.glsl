// plaid: channel by channel: each of r, g, b a scalar sum of the two band
// masks, the masks from floor(x + 0.6) - floor(x) turned around
// (1 - that is 1 where fract(x) < 0.4).
vec3 shade(vec2 uv)
{
    float xs = 3.0 * uv.s;
    float xt = 3.0 * uv.t;
    float a = 1.0 - (floor(xs + 0.6) - floor(xs));
    float b = 1.0 - (floor(xt + 0.6) - floor(xt));
    float r = 0.15 + 0.50 * a + 0.30 * b;
    float g = 0.25 + 0.10 * a + 0.35 * b;
    float bl = 0.20 + 0.05 * a + 0.05 * b;
    return vec3(r, g, bl);
}
