// Truchet tiling of quarter-circle arcs, a per-cell hash choosing one of two orientations (Shadertoy truchet style).
#define SCALE 8.
#define LINE .08

float h21(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453); }

void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    vec2 uv = (fragCoord - .5*iResolution.xy)/iResolution.y;
    uv = uv*SCALE + vec2(.2, .1)*iTime;

    vec2 id = floor(uv);
    vec2 gv = fract(uv) - .5;

    // flip the tile half of the time
    float flip = h21(id) < .5 ? -1. : 1.;
    gv.x *= flip;

    // distance to the two arcs centred on opposite corners
    float d = min(abs(length(gv - .5) - .5), abs(length(gv + .5) - .5));
    float line = smoothstep(LINE, LINE*.6, d);

    vec3 bg = mod(id.x + id.y, 2.) > .5 ? vec3(.12, .1, .16) : vec3(.16, .12, .2);
    vec3 col = mix(bg, vec3(.95, .75, .3), line);
    fragColor = vec4(col, 1.);
}
