// Speckled tiles, three.js ShaderMaterial built with vite-plugin-glsl: its #include './x'; chunk syntax.
uniform float uTime;
varying vec2 vUv;

#include '../include/lib/hash.glsl';

void main()
{
    vec2 grid = vUv * 12.0;
    vec2 cell = floor(grid);
    vec2 local = fract(grid) - 0.5;
    float r = random(cell);
    float spot = 1.0 - smoothstep(0.18, 0.22, length(local - (random2(cell) - 0.5) * 0.4));
    vec3 tile = mix(vec3(0.12, 0.14, 0.2), vec3(0.9, 0.6, 0.3), r);
    gl_FragColor = vec4(mix(tile, vec3(1.0), spot * step(0.4, r)), 1.0);
}
