// stripes: four stripes per texture unit along t, white on the first 30% of
// each period: 1 - step(0.3, fract(4t)).
float shade(vec2 uv)
{
    return 1.0 - step(0.3, fract(4.0 * uv.t));
}
