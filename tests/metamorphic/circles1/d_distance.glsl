// circles1: distance() from the cell centre (0.5, 0.5) of the fract'ed cell
// coordinate, compared <= the radius.
float shade(vec2 uv)
{
    return distance(fract(10.0 * uv), vec2(0.5, 0.5)) <= 0.4472136 ? 1.0 : 0.0;
}
