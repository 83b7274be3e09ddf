// Ripples as Shadertoy ran a shader before mainImage: void main() writing
// gl_FragColor, reading the player's iResolution and iGlobalTime undeclared.
#ifdef GL_ES
precision mediump float;
#endif

float ring(vec2 p, float t)
{
    return 0.5 + 0.5 * sin(length(p) * 40.0 - t * 3.0);
}

void main(void)
{
    vec2 uv = gl_FragCoord.xy / iResolution.xy;
    vec2 p = (2.0 * gl_FragCoord.xy - iResolution.xy) / iResolution.y;
    float v = ring(p, iGlobalTime) * smoothstep(1.2, 0.2, length(p));
    gl_FragColor = vec4(v, uv.x * v, uv.y, 1.0);
}
