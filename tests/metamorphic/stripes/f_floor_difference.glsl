// stripes: floor(x) - floor(x - 0.3) with x = 4t is 1 where fract(x) < 0.3 and
// 0 elsewhere: the stripes from two floors, no comparison.
float shade(vec2 uv)
{
    float x = 4.0 * uv.t;
    return floor(x) - floor(x - 0.3);
}
