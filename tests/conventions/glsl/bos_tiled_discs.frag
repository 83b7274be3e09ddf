// Tiled discs with a radius pulsing across the grid, in the style of The Book of Shaders (patterns chapter).
#ifdef GL_ES
precision mediump float;
#endif

#define PI 3.14159265359

uniform vec2 u_resolution;
uniform vec2 u_mouse;
uniform float u_time;

float disc(vec2 st, float radius) {
    float d = distance(st, vec2(0.5));
    return 1.0 - smoothstep(radius - 0.02, radius + 0.02, d);
}

vec2 tile(vec2 st, float zoom) {
    st *= zoom;
    return fract(st);
}

void main() {
    vec2 st = gl_FragCoord.xy/u_resolution.xy;
    st.x *= u_resolution.x/u_resolution.y;
    vec3 color = vec3(0.0);

    vec2 cell = tile(st, 5.0);
    float radius = 0.3 + 0.1*sin(u_time*PI*0.5 + st.x*2.0 + st.y);
    color = mix(vec3(0.12, 0.10, 0.25), vec3(0.95, 0.70, 0.30), disc(cell, radius));

    gl_FragColor = vec4(color,1.0);
}
