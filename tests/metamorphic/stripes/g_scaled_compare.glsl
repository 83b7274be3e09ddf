// stripes: the comparison scaled by ten, 10 fract(4t) < 3, and written as a
// bool converted to float.
float shade(vec2 uv)
{
    return float(10.0 * fract(4.0 * uv.t) < 3.0);
}
