// plaid: in texture units: mod(x, 1/3) against the band width 0.4 / 3, with
// the bands as bools converted to float.
vec3 shade(vec2 uv)
{
    float a = float(mod(uv.s, 1.0 / 3.0) < 0.4 / 3.0);
    float b = float(mod(uv.t, 1.0 / 3.0) < 0.4 / 3.0);
    return vec3(0.15, 0.25, 0.20) + a * vec3(0.50, 0.10, 0.05) + b * vec3(0.30, 0.35, 0.05);
}
