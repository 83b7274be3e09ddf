// mosaic(st, cells): a vec3 mosaic of jittered tiles coloured by a cosine palette, as a glslify/stack.gl module (pragma export).
// clbl: --entry mosaic --uniform cells=6 -I include
#include "lib/hash.glsl"

vec3 palette(float t) {
  return vec3(0.5) + vec3(0.5) * cos(6.28318 * (vec3(1.0) * t + vec3(0.0, 0.33, 0.67)));
}

vec3 mosaic(vec2 st, float cells) {
  vec2 g = st * cells;
  vec2 id = floor(g);
  vec2 f = fract(g);
  vec2 jitter = 0.15 + 0.7 * random2(id);
  float inner = smoothstep(0.5, 0.45, max(abs(f.x - jitter.x), abs(f.y - jitter.y)) + 0.15);
  return mix(vec3(0.05), palette(random(id)), inner);
}

#pragma glslify: export(mosaic)
