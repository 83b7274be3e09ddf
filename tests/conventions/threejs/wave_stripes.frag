// Wavy two-colour stripes on vUv with an opacity uniform, three.js ShaderMaterial style (transparent material).
// clbl: --uniform colorA=0.1,0.1,0.3 --uniform colorB=1,0.8,0.4 --uniform frequency=14 --uniform opacity=0.9
uniform vec3 colorA;
uniform vec3 colorB;
uniform float frequency;
uniform float opacity;
uniform float time;

varying vec2 vUv;

void main() {
    float offset = 0.05 * sin(vUv.x * 12.0 + time * 2.0);
    float s = fract((vUv.y + offset) * frequency);
    float mask = smoothstep(0.2, 0.25, s) * (1.0 - smoothstep(0.7, 0.75, s));
    gl_FragColor = vec4(mix(colorA, colorB, mask), opacity);
}
