// random / random2: sin-based hashes of a 2-D cell, lygia style with include guards and a tunable scale macro.
#ifndef RANDOM_SCALE
#define RANDOM_SCALE vec2(443.897, 441.423)
#endif

#ifndef FNC_RANDOM
#define FNC_RANDOM
float random(in vec2 st) {
    return fract(sin(dot(st, vec2(12.9898, 78.233))) * 43758.5453);
}

vec2 random2(in vec2 st) {
    st = fract(st * RANDOM_SCALE);
    st += dot(st, st.yx + 19.19);
    return fract((st.x + st.y) * st.yx);
}
#endif
