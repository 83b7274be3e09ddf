// rotate2: turn a 2-D coordinate about a centre (default the unit square's), lygia style with an include guard; no mat2.
#include "const.glsl"

#ifndef ROTATE_CENTER
#define ROTATE_CENTER vec2(0.5)
#endif

#ifndef FNC_ROTATE2
#define FNC_ROTATE2
vec2 rotate2(in vec2 st, in float radians) {
    float c = cos(radians);
    float s = sin(radians);
    vec2 p = st - ROTATE_CENTER;
    return vec2(c * p.x - s * p.y, s * p.x + c * p.y) + ROTATE_CENTER;
}
#endif
