// Pointy-top hexagonal tiling: edges, centre dots and a per-cell tint, in the Shadertoy hex-grid style.
const float SQ3 = 1.7320508;

// distance-like measure whose level sets are hexagons (inradius 0.5 at 0.5)
float hexLen( vec2 p )
{
    p = abs(p);
    return max(p.x, dot(p, vec2(0.5, 0.8660254)));
}

// offset of p from the nearest hexagon centre (two interleaved rectangular lattices)
vec2 hexLocal( vec2 p )
{
    vec2 r = vec2(1.0, SQ3);
    vec2 a = mod(p, r) - 0.5*r;
    vec2 b = mod(p - 0.5*r, r) - 0.5*r;
    return dot(a, a) < dot(b, b) ? a : b;
}

void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    vec2 p = 5.0*(fragCoord - 0.5*iResolution.xy)/iResolution.y;
    vec2 h = hexLocal(p);
    vec2 id = p - h;                       // the cell's centre, a unique id

    float edge = 0.5 - hexLen(h);          // 0 on the border
    float tint = fract(sin(dot(id, vec2(41.3, 289.1)))*17143.7);

    vec3 col = 0.5 + 0.4*cos(6.2831*(tint + vec3(0.0, 0.33, 0.67)) + iTime);
    col *= smoothstep(0.0, 0.05, edge);
    col = mix(col, vec3(1.0), smoothstep(0.12, 0.1, length(h)));
    fragColor = vec4(col, 1.0);
}
