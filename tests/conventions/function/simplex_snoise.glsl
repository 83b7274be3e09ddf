// snoise(v): 2-D simplex noise on a skewed lattice, corners hashed by a mod-289 permutation polynomial, in the style of the webgl-noise library.
// clbl: --entry snoise
vec3 wrap289(vec3 x) { return x - floor(x * (1.0 / 289.0)) * 289.0; }
vec2 wrap289(vec2 x) { return x - floor(x * (1.0 / 289.0)) * 289.0; }
vec3 scramble(vec3 x) { return wrap289(((x * 34.0) + 1.0) * x); }

// the contribution of one corner: a radial bump times a ramp along the corner's gradient
float corner(vec2 d, float h) {
  float angle = h * (6.2831853 / 289.0);
  float bump = max(0.5 - dot(d, d), 0.0);
  bump *= bump;
  return bump * bump * dot(vec2(cos(angle), sin(angle)), d);
}

float snoise(vec2 v) {
  v *= 6.0;
  const float SKEW = 0.36602540378;    // (sqrt(3) - 1) / 2
  const float UNSKEW = 0.21132486540;  // (3 - sqrt(3)) / 6
  // the triangle's first corner, then the offsets to all three
  vec2 base = floor(v + (v.x + v.y) * SKEW);
  vec2 d0 = v - base + (base.x + base.y) * UNSKEW;
  vec2 mid = (d0.x > d0.y) ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
  vec2 d1 = d0 - mid + UNSKEW;
  vec2 d2 = d0 - 1.0 + 2.0 * UNSKEW;

  vec2 cell = wrap289(base);
  vec3 h = scramble(scramble(cell.y + vec3(0.0, mid.y, 1.0)) + cell.x + vec3(0.0, mid.x, 1.0));
  float n = corner(d0, h.x) + corner(d1, h.y) + corner(d2, h.z);
  return 0.5 + 35.0 * n;
}
