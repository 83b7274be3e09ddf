// triangle: if/else on the half of the period with an early return in each
// branch, the rising branch written as 2 (f - 0.5).
float shade(vec2 uv)
{
    float f = 2.0 * uv.s - floor(2.0 * uv.s);
    if (f >= 0.5) {
        return 2.0 * (f - 0.5);
    } else {
        return 1.0 - 2.0 * f;
    }
}
