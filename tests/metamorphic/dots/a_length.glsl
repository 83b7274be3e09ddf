// dots: white discs of radius 0.35 (cell units) centred in the cells of a grid
// of four cells per texture unit: length(fract(4 uv) - 0.5) < 0.35.
float shade(vec2 uv)
{
    return length(fract(4.0 * uv) - 0.5) < 0.35 ? 1.0 : 0.0;
}
