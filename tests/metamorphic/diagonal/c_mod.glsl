// diagonal: in texture units: mod(s + t, 0.5) below a quarter.
float shade(vec2 uv)
{
    return mod(uv.x + uv.y, 0.5) < 0.25 ? 1.0 : 0.0;
}
