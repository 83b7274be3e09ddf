// rings: in texture units: mod(|uv|, 1/3) against half a ring width, 1/6.
float shade(vec2 uv)
{
    return mod(length(uv), 1.0 / 3.0) >= 1.0 / 6.0 ? 1.0 : 0.0;
}
