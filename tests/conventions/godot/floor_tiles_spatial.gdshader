// Floor tiles with grout and a per-tile shade on a 3-D mesh; Godot 4 spatial style writing ALBEDO and ROUGHNESS.
shader_type spatial;

uniform vec3 tile_color : source_color = vec3(0.75, 0.72, 0.65);
uniform vec3 grout_color : source_color = vec3(0.25, 0.24, 0.22);
uniform float tiles = 8.0;
uniform float grout : hint_range(0.0, 0.2) = 0.05;

float tile_hash(vec2 p) {
	return fract(sin(dot(p, vec2(91.7, 37.3))) * 24634.63);
}

void fragment() {
	vec2 t = UV * tiles;
	vec2 f = fract(t);
	vec2 e = smoothstep(vec2(0.0), vec2(grout), f) * smoothstep(vec2(0.0), vec2(grout), 1.0 - f);
	float shade = 0.85 + 0.15 * tile_hash(floor(t));
	ALBEDO = mix(grout_color, tile_color * shade, e.x * e.y);
	ROUGHNESS = 0.8;
}
