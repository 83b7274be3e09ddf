// dots: scalar code, the squared distance written out as dx*dx + dy*dy and
// compared <= the squared radius.
float shade(vec2 uv)
{
    float dx = fract(4.0 * uv.x) - 0.5;
    float dy = fract(4.0 * uv.y) - 0.5;
    return dx * dx + dy * dy <= 0.1225 ? 1.0 : 0.0;
}
