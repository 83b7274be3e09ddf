// zigzag: the stripes from two floors: floor(z + 0.5) - floor(z) is 1 on the
// second half of each period, so the white first half is one minus it; the
// triangle wave's fract written as s - floor(s).
float shade(vec2 uv)
{
    float f = uv.s - floor(uv.s);
    float z = 3.0 * uv.t + abs(2.0 * f - 1.0);
    return 1.0 - (floor(z + 0.5) - floor(z));
}
