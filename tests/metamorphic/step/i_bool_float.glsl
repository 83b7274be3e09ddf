// step, as a bool converted to float: float(s >= 0) is 1 or 0.
float shade(vec2 uv)
{
    bool right = uv.s >= 0.0;
    return float(right);
}
