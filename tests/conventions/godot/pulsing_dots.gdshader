// A grid of dots pulsing in a wave over the sprite, Godot 4 canvas_item style with render_mode unshaded and COLOR.rgb.
shader_type canvas_item;
render_mode unshaded;

uniform vec4 background : source_color = vec4(0.08, 0.06, 0.12, 1.0);
uniform vec4 dot_color : source_color = vec4(0.4, 0.9, 0.8, 1.0);
uniform float cells : hint_range(2.0, 40.0) = 12.0;
uniform float radius : hint_range(0.0, 0.5) = 0.3;
uniform float speed = 2.0;

void fragment() {
	vec2 grid = UV * cells;
	vec2 local = fract(grid) - 0.5;
	vec2 cell = floor(grid);
	float pulse = 0.5 + 0.5 * sin(TIME * speed - (cell.x + cell.y) * 0.5);
	float r = radius * (0.6 + 0.4 * pulse);
	float d = smoothstep(r, r - 0.05, length(local));
	COLOR.rgb = mix(background.rgb, dot_color.rgb, d);
}
