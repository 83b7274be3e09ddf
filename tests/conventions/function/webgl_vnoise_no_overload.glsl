// vnoise(p): webgl_vnoise.glsl with its mod289 overloads renamed: the same program.
// clbl: --entry vnoise
float mod289f(float x) {
  return x - floor(x * (1.0 / 289.0)) * 289.0;
}

vec2 mod289(vec2 x) {
  return x - floor(x * (1.0 / 289.0)) * 289.0;
}

float permute(float x) {
  return mod289f(((x * 34.0) + 10.0) * x);
}

// a lattice value in [0, 1)
float lattice(vec2 i) {
  i = mod289(i);
  return fract(permute(permute(i.x) + i.y) * (1.0 / 41.0));
}

float vnoise(vec2 p) {
  p *= 8.0;
  vec2 i = floor(p);
  vec2 f = fract(p);
  vec2 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);  // quintic fade
  float a = lattice(i);
  float b = lattice(i + vec2(1.0, 0.0));
  float c = lattice(i + vec2(0.0, 1.0));
  float d = lattice(i + vec2(1.0, 1.0));
  return mix(mix(a, b, u.x), mix(c, d, u.x), u.y);
}
