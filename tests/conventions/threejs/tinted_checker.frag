// Scrolling checkerboard on vUv tinted by a uColor uniform, three.js ShaderMaterial style (uniforms set from JavaScript).
// clbl: --uniform uColor=0.95,0.45,0.1 --uniform uScale=10
uniform vec3 uColor;
uniform float uScale;
uniform float uTime;

varying vec2 vUv;

void main() {
    vec2 uv = vUv + vec2(uTime * 0.05, 0.0);
    vec2 cell = floor(uv * uScale);
    float checker = mod(cell.x + cell.y, 2.0);
    vec3 base = mix(vec3(0.08), uColor, checker);
    gl_FragColor = vec4(base, 1.0);
}
