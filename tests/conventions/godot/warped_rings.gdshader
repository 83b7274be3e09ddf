// Concentric rings around the UV centre, bent by a "warp" uniform left without a default (Godot reads it as 0 until set).
shader_type canvas_item;

uniform float warp;
uniform float rings : hint_range(1.0, 50.0) = 10.0;
uniform vec4 ring_color : source_color = vec4(0.95, 0.85, 0.5, 1.0);

void fragment() {
	vec2 p = UV - vec2(0.5);
	float a = atan(p.y, p.x);
	float r = length(p) * (1.0 + warp * sin(a * 4.0 + TIME));
	float ring = smoothstep(0.35, 0.5, abs(fract(r * rings) - 0.5) * 2.0);
	COLOR.rgb = mix(vec3(0.1, 0.05, 0.15), ring_color.rgb, ring);
	COLOR.a = 1.0;
}
