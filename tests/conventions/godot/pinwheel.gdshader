// Tiled spinning pinwheels of petals using Godot's PI and TAU constants and an int uniform; Godot 4 canvas_item style.
shader_type canvas_item;

uniform int petals : hint_range(2, 12) = 5;
uniform vec4 color_a : source_color = vec4(0.95, 0.3, 0.35, 1.0);
uniform vec4 color_b : source_color = vec4(0.2, 0.35, 0.9, 1.0);
uniform float spin = 0.5;
uniform float tiles = 3.0;

void fragment() {
	vec2 p = fract(UV * tiles) * 2.0 - 1.0;
	float a = atan(p.y, p.x) + TIME * spin;
	float sector = fract(a / TAU * float(petals));
	float edge = smoothstep(0.48, 0.52, sector);
	float r = length(p);
	float disc = 1.0 - smoothstep(0.85, 0.9, r + 0.1 * cos(a * float(petals) * 2.0 + PI));
	vec3 col = mix(color_a.rgb, color_b.rgb, edge);
	COLOR = vec4(col * disc, 1.0);
}
