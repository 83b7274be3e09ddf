// softstripe: in texture units: the phase from mod(s, 0.5) and the ramp edges
// scaled to match (0.1 .. 0.15 and 0.35 .. 0.4).
float shade(vec2 uv)
{
    float x = mod(uv.s, 0.5);
    return smoothstep(0.1, 0.15, x) - smoothstep(0.35, 0.4, x);
}
