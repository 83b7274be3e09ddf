// Tiles of three moving metaballs summed into non-const globals by a helper function, WebGL1 Book-of-Shaders-era style.
#ifdef GL_ES
precision mediump float;
#endif

uniform vec2 u_resolution;
uniform float u_time;

float field;   // accumulated by addBall()
vec3 tint;

void addBall(vec2 st, vec2 center, float radius, vec3 col) {
    vec2 d = st - center;
    float v = radius*radius/max(dot(d, d), 0.0001);
    field += v;
    tint += col*v;
}

void main() {
    vec2 st = gl_FragCoord.xy/u_resolution.xy;
    st.x *= u_resolution.x/u_resolution.y;
    st = fract(st*2.0);   // one set of balls per tile

    field = 0.0;
    tint = vec3(0.0);
    float t = u_time*0.5;
    addBall(st, vec2(0.5 + 0.25*cos(t), 0.5 + 0.2*sin(1.3*t)), 0.12, vec3(1.0, 0.4, 0.2));
    addBall(st, vec2(0.5 + 0.2*sin(0.7*t), 0.5 + 0.25*cos(t)), 0.10, vec3(0.2, 0.6, 1.0));
    addBall(st, vec2(0.3, 0.6 + 0.2*sin(1.7*t)), 0.08, vec3(0.3, 1.0, 0.4));

    vec3 color = tint/field*smoothstep(0.9, 1.1, field);
    gl_FragColor = vec4(color, 1.0);
}
