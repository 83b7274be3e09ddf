// Checker texture node in the style of Blender's GPU node library (node_tex_checker with out color/fac); colour output.
// clbl: --entry node_tex_checker --uniform color1=0.8,0.8,0.8,1 --uniform color2=0.2,0.2,0.2,1 --uniform scale=5
void node_tex_checker(vec3 co, vec4 color1, vec4 color2, float scale, out vec4 color, out float fac)
{
  /* nudge unit coordinates off cell borders */
  vec3 p = floor(co * scale + 1e-6);
  float parity = mod(p.x + p.y + p.z, 2.0);

  fac = 1.0 - parity;
  color = mix(color2, color1, fac);
}
