#version 300 es
// Interference of three moving circular wave sources, glslViewer / WebGL2 style (#version 300 es, out vec4).
precision highp float;

uniform vec2 u_resolution;
uniform float u_time;

out vec4 fragColor;

float wave(vec2 p, vec2 source, float k) {
    return sin(distance(p, source)*k - u_time*3.0);
}

void main() {
    vec2 st = gl_FragCoord.xy/u_resolution.xy;
    st.x *= u_resolution.x/u_resolution.y;

    float t = u_time*0.2;
    float h = wave(st, vec2(0.2, 0.3) + 0.1*vec2(cos(t), sin(t)), 40.0);
    h += wave(st, vec2(0.8, 0.4), 35.0);
    h += wave(st, vec2(0.5, 0.9), 45.0);
    h /= 3.0;

    vec3 color = mix(vec3(0.02, 0.1, 0.25), vec3(0.6, 0.9, 1.0), smoothstep(-0.4, 0.6, h));
    fragColor = vec4(color, 1.0);
}
