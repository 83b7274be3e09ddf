// Radial sunbursts (rotating rays, rings) repeated over the UVs, three.js ShaderMaterial style.
// clbl: --uniform color=0.2,0.6,1.0 --uniform rays=12
uniform vec3 color;
uniform float rays;
uniform float time;

varying vec2 vUv;

void main() {
    vec2 p = fract(vUv * 2.0) - 0.5;   // repeat twice per UV unit
    float r = length(p);
    float a = atan(p.y, p.x);

    float ray = smoothstep(-0.2, 0.2, sin(a * rays + time));
    float ring = smoothstep(0.4, 0.5, abs(fract(r * 8.0 - time * 0.5) - 0.5) * 2.0);

    vec3 col = mix(color * 0.3, color, ray);
    col = mix(col, vec3(1.0), 0.35 * ring);
    col *= 1.0 - smoothstep(0.45, 0.7, r);
    gl_FragColor = vec4(col, 1.0);
}
