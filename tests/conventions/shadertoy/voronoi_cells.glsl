// Animated Voronoi cells (nearest-point distance and a cell colour) with a 3x3 neighbour loop, Shadertoy cellular style.
vec2 hash2( vec2 p )
{
    p = vec2( dot(p, vec2(127.1,311.7)), dot(p, vec2(269.5,183.3)) );
    return fract(sin(p)*43758.5453);
}

void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    vec2 p = 6.0*fragCoord/iResolution.y;
    vec2 n = floor(p);
    vec2 f = fract(p);

    float md = 8.0;
    vec2 cell = vec2(0.0);
    for( int j=-1; j<=1; j++ )
    for( int i=-1; i<=1; i++ )
    {
        vec2 g = vec2(float(i), float(j));
        vec2 o = hash2(n + g);
        o = 0.5 + 0.4*sin(iTime + 6.2831*o);   // animate the points
        vec2 r = g + o - f;
        float d = dot(r, r);
        if( d < md )
        {
            md = d;
            cell = n + g;
        }
    }

    vec3 col = 0.55 + 0.35*cos(6.2831*hash2(cell).x + vec3(0.0, 1.0, 2.0));
    col *= 0.6 + 0.4*sqrt(md);
    col = mix(vec3(1.0), col, smoothstep(0.02, 0.05, md));
    fragColor = vec4(col, 1.0);
}
