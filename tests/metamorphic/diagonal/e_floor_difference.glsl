// diagonal: floor arithmetic, 1 - (floor(x + 0.5) - floor(x)) (1 on the first
// half of each period) with x = 2s + 2t.
float shade(vec2 uv)
{
    float x = 2.0 * uv.s + 2.0 * uv.t;
    return 1.0 - floor(x + 0.5) + floor(x);
}
