// rotate2: include/lib/rotate.glsl with its parameter "radians" renamed "angle": a spelling of the same function (a parameter may hide a builtin, as there).
#include "const.glsl"

#ifndef ROTATE_CENTER
#define ROTATE_CENTER vec2(0.5)
#endif

#ifndef FNC_ROTATE2_ANGLE
#define FNC_ROTATE2_ANGLE
vec2 rotate2(in vec2 st, in float angle) {
    float c = cos(angle);
    float s = sin(angle);
    vec2 p = st - ROTATE_CENTER;
    return vec2(c * p.x - s * p.y, s * p.x + c * p.y) + ROTATE_CENTER;
}
#endif
