// Diagonal scrolling stripes with a tint colour; Godot 4 canvas_item style (uniform hints, defaults, TIME).
shader_type canvas_item;

uniform vec4 tint : source_color = vec4(1.0, 0.5, 0.2, 1.0);
uniform float scale : hint_range(1.0, 32.0, 0.5) = 8.0;
uniform float speed = 1.0;

void fragment() {
	float s = fract((UV.x + UV.y) * scale - TIME * speed);
	float band = smoothstep(0.45, 0.5, s) - smoothstep(0.95, 1.0, s);
	COLOR = vec4(mix(vec3(0.1), tint.rgb, band), tint.a);
}
