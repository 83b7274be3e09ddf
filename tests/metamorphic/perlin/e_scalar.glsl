// perlin: the octave point as two scalars x and y updated separately, and the
// final mapping as min(max(...)) instead of saturate.
float shade(vec2 uv)
{
    float x = 2.0 * uv.x;
    float y = 2.0 * uv.y;
    float n = 0.0;
    float amp = 0.5;
    for (int i = 0; i < 4; i++) {
        n += amp * pnoise(vec2(x, y));
        x = 2.0 * x + 17.0;
        y = 2.0 * y + 31.0;
        amp = amp * 0.5;
    }
    return min(max(0.5 + n, 0.0), 1.0);
}
