// snoise(v): 2-D simplex noise on a skewed lattice, corners hashed by a mod-289 permutation polynomial, in the style of the webgl-noise library.
// clbl: --entry snoise
vec3 wrap289(vec3 x) { return x - floor(x * (1.0 / 289.0)) * 289.0; }
vec2 wrap289(vec2 x) { return x - floor(x * (1.0 / 289.0)) * 289.0; }
vec3 scramble(vec3 x) { return wrap289(((x * 34.0) + 1.0) * x); }

float snoise(vec2 v) {
  v *= 6.0;
  const float SKEW = 0.36602540378;    // (sqrt(3) - 1) / 2
  const float UNSKEW = 0.21132486540;  // (3 - sqrt(3)) / 6
  // the simplex's first corner and the offsets to the others
  vec2 base = floor(v + dot(v, vec2(SKEW)));
  vec2 d0 = v - base + dot(base, vec2(UNSKEW));
  vec2 step1 = (d0.x > d0.y) ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
  vec2 d1 = d0 - step1 + UNSKEW;
  vec2 d2 = d0 - 1.0 + 2.0 * UNSKEW;

  base = wrap289(base);
  vec3 h = scramble(scramble(base.y + vec3(0.0, step1.y, 1.0)) + base.x + vec3(0.0, step1.x, 1.0));

  // radial falloff of each corner's contribution
  vec3 fall = max(0.5 - vec3(dot(d0, d0), dot(d1, d1), dot(d2, d2)), 0.0);
  fall = fall * fall;
  fall = fall * fall;

  // gradients from the hash: points on a line folded into a diamond
  vec3 gx = 2.0 * fract(h * (1.0 / 41.0)) - 1.0;
  vec3 gy = abs(gx) - 0.5;
  vec3 gx2 = gx - floor(gx + 0.5);
  fall *= 1.79284291400159 - 0.85373472095314 * (gx2 * gx2 + gy * gy);

  vec3 dots = vec3(gx2.x * d0.x + gy.x * d0.y, gx2.y * d1.x + gy.y * d1.y, gx2.z * d2.x + gy.z * d2.y);
  return 0.5 + 0.5 * 130.0 * dot(fall, dots);
}
