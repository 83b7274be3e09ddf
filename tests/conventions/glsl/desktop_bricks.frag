// Running-bond brick wall with mortar, desktop GLSL 3.30 style with uniform initializers (values come from the source).
#version 330

uniform vec2 u_resolution;
uniform float u_scale = 6.0;
uniform vec3 u_brick = vec3(0.70, 0.25, 0.15);
uniform vec3 u_mortar = vec3(0.85, 0.82, 0.75);
uniform float u_mortarWidth = 0.06;

out vec4 fragColor;

void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution.xy;
    st *= vec2(u_scale, u_scale * 2.0);

    float row = floor(st.y);
    st.x += 0.5 * mod(row, 2.0);          // offset every other row

    vec2 f = fract(st);
    vec2 w = vec2(u_mortarWidth * 0.5, u_mortarWidth);
    vec2 inside = smoothstep(w * 0.5, w, f) * smoothstep(w * 0.5, w, 1.0 - f);

    float shade = 0.85 + 0.15 * fract(sin(dot(floor(st), vec2(12.7, 78.3))) * 9137.31);
    vec3 color = mix(u_mortar, u_brick * shade, inside.x * inside.y);
    fragColor = vec4(color, 1.0);
}
