// Tiles of a polar "gear" whose tooth count follows the mouse, plus a plotted sine curve; The Book of Shaders style (shapes / shaping functions).
#ifdef GL_ES
precision mediump float;
#endif

#define PI 3.14159265359
#define TWO_PI 6.28318530718

uniform vec2 u_resolution;
uniform vec2 u_mouse;
uniform float u_time;

// 1.0 near y == target, fading out over w
float band(float y, float target, float w) {
    return 1.0 - smoothstep(0.0, w, abs(y - target));
}

void main(){
    vec2 st = gl_FragCoord.xy/u_resolution.xy;
    st = fract(st*3.0);   // repeat the tile
    vec3 color = vec3(0.0);

    vec2 pos = vec2(0.5) - st;
    float r = length(pos)*2.0;
    float a = atan(pos.y,pos.x);

    float teeth = 6.0 + floor(u_mouse.x/u_resolution.x*6.0);
    float f = 0.6 + 0.08*smoothstep(-0.3, 0.3, cos(a*teeth + u_time));
    color = vec3(1.0 - smoothstep(f, f + 0.02, r)) * vec3(0.3, 0.7, 0.9);

    float y = 0.5 + 0.2*sin(st.x*TWO_PI*2.0 + u_time);
    color = mix(color, vec3(1.0, 0.3, 0.2), band(st.y, y, 0.01));

    gl_FragColor = vec4(color,1.0);
}
