// Sine-sum plasma on the mesh UVs, three.js ShaderMaterial style (a time uniform, varying vUv, gl_FragColor).
uniform float time;
varying vec2 vUv;

void main() {
    vec2 p = vUv * 8.0 - 4.0;
    float v = sin(p.x + time);
    v += sin((p.y + time) * 0.5);
    v += sin((p.x + p.y + time) * 0.5);
    vec2 c = p + 2.0 * vec2(sin(time / 3.0), cos(time / 2.0));
    v += sin(sqrt(c.x * c.x + c.y * c.y + 1.0) + time);
    v *= 0.5;

    vec3 col = vec3(0.5 + 0.5 * sin(3.14159 * v),
                    0.5 + 0.5 * sin(3.14159 * v + 2.094),
                    0.5 + 0.5 * sin(3.14159 * v + 4.188));
    gl_FragColor = vec4(col, 1.0);
}
