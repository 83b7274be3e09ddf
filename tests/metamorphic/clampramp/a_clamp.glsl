// clampramp: a triangle wave along s (four per texture unit) clamped to
// [0.2, 0.8], then eased by smoothstep: flat shelves at both clamp levels.
float shade(vec2 uv)
{
    float x = 2.0 * abs(fract(4.0 * uv.s) - 0.5);
    return smoothstep(0.0, 1.0, clamp(x, 0.2, 0.8));
}
