// stripes(st, width): lygia_stripes.glsl spelled without its stripes(st) overload and with lib/rotate_angle.glsl (a parameter not named radians): the same program.
// clbl: --entry stripes --uniform width=0.3 -I include
#include "lib/const.glsl"
#include "lib/rotate_angle.glsl"

#ifndef STRIPES_ANGLE
#define STRIPES_ANGLE (PI * 0.25)
#endif

#ifndef STRIPES_FREQ
#define STRIPES_FREQ 10.0
#endif

#ifndef FNC_STRIPES
#define FNC_STRIPES
float stripes(vec2 st, float width) {
    st = rotate2(st, STRIPES_ANGLE);
    float x = fract(st.x * STRIPES_FREQ);
    return smoothstep(0.0, 0.02, x) * (1.0 - smoothstep(width, width + 0.02, x));
}
#endif
