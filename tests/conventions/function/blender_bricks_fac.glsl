// Brick texture node in the style of Blender's GPU node library, read through its second output (--output fac: the mortar mask).
// clbl: --entry node_tex_brick --output fac --uniform color1=0.8,0.3,0.2,1 --uniform color2=0.6,0.2,0.1,1 --uniform mortar=0.9,0.9,0.85,1 --uniform scale=4 --uniform mortar_size=0.04 --uniform offset=0.5 --uniform brick_width=0.5 --uniform row_height=0.25
float brick_noise(float n)
{
  /* cheap integer-free hash of a brick number */
  return fract(sin(n * 12.9898) * 43758.5453);
}

void node_tex_brick(vec3 co,
                    vec4 color1,
                    vec4 color2,
                    vec4 mortar,
                    float scale,
                    float mortar_size,
                    float offset,
                    float brick_width,
                    float row_height,
                    out vec4 color,
                    out float fac)
{
  vec2 p = co.xy * scale;
  float row = floor(p.y / row_height);
  float x = p.x + offset * brick_width * mod(row, 2.0);
  float column = floor(x / brick_width);

  float bx = x - column * brick_width;
  float by = p.y - row * row_height;
  float edge = min(min(bx, brick_width - bx), min(by, row_height - by));

  float tint = brick_noise(column + 37.0 * row);
  vec4 brick = mix(color1, color2, tint);

  fac = edge < mortar_size ? 1.0 : 0.0;
  color = mix(brick, mortar, fac);
}
