// checker: squares of side 0.5, white where the half-period indices floor(2s)
// and floor(2t) have the same parity: 1 - mod(floor(2s) + floor(2t), 2).
float shade(vec2 uv)
{
    return 1.0 - mod(floor(2.0 * uv.s) + floor(2.0 * uv.t), 2.0);
}
