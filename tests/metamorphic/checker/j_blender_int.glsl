// checker: Blender's node spelling: integer indices of the half-periods taken
// as int(abs(floor(2s))), white where their remainders by 2 are equal.
float shade(vec2 uv)
{
    int xi = int(abs(floor(2.0 * uv.s)));
    int yi = int(abs(floor(2.0 * uv.t)));
    return (xi % 2 == yi % 2) ? 1.0 : 0.0;
}
