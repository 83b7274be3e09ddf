// step, as one minus the mirrored step: step(uv.s, 0.0) is 1 where s <= 0, so
// 1 - step(uv.s, 0.0) is 1 where s > 0 (edge and value swapped in the call).
float shade(vec2 uv)
{
    return 1.0 - step(uv.s, 0.0);
}
