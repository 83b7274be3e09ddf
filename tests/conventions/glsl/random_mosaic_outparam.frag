// Random mosaic of mirrored diagonal tiles; helpers return the cell through out/inout parameters (Book of Shaders "random" chapter style).
#ifdef GL_ES
precision mediump float;
#endif

uniform vec2 u_resolution;
uniform float u_time;

float random(vec2 st) {
    return fract(sin(dot(st.xy, vec2(19.19, 73.77)))*51413.37);
}

// split st into the integer cell and the position inside it
void tileOf(in vec2 st, in float zoom, out vec2 ipos, out vec2 fpos) {
    st *= zoom;
    ipos = floor(st);
    fpos = fract(st);
}

// mirror the tile according to a random index in [0, 1)
void mirrorTile(inout vec2 st, float index) {
    if (index > 0.75) {
        st = vec2(1.0) - st;
    } else if (index > 0.5) {
        st = vec2(1.0 - st.x, st.y);
    } else if (index > 0.25) {
        st = vec2(st.x, 1.0 - st.y);
    }
}

void main() {
    vec2 st = gl_FragCoord.xy/u_resolution.xy;
    vec2 ipos, fpos;
    tileOf(st, 10.0, ipos, fpos);
    mirrorTile(fpos, random(ipos + floor(u_time*0.5)));

    float tri = smoothstep(-0.02, 0.02, fpos.x - fpos.y);
    vec3 color = mix(vec3(0.1, 0.12, 0.2), vec3(0.9, 0.85, 0.6), tri);
    gl_FragColor = vec4(color, 1.0);
}
