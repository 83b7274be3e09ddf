// random(st): a lygia-style hash with one overload per argument type; the entry is the
// overload of a vec2 coordinate, and a parameter named time is the scene's time.
// clbl: --entry random
#ifndef FNC_RANDOM
#define FNC_RANDOM
float random(in float x) {
    return fract(sin(x * 12.9898) * 43758.5453);
}

float random(in vec2 st, in float time) {
    vec2 cell = floor(st * 6.0);
    return fract(sin(dot(cell + floor(time), vec2(12.9898, 78.233))) * 43758.5453);
}

float random(in vec3 pos) {
    return fract(sin(dot(pos, vec3(70.9898, 78.233, 32.4355))) * 43758.5453);
}
#endif
