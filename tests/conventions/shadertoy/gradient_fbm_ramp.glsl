// Gradient-noise fBm through a colour ramp (sand, rock, snow), rotated octaves, in the Shadertoy "terrain colours" manner.
vec2 grad2( vec2 c )
{
    // a pseudo-random unit-ish gradient per lattice point
    c = vec2( dot(c, vec2(269.5, 183.3)), dot(c, vec2(113.5, 271.9)) );
    return -1.0 + 2.0*fract( sin(c)*43758.5453123 );
}

float gnoise( in vec2 p )
{
    vec2 i = floor( p );
    vec2 f = fract( p );
    vec2 w = f*f*f*(f*(f*6.0 - 15.0) + 10.0);

    float n00 = dot( grad2(i + vec2(0.0, 0.0)), f - vec2(0.0, 0.0) );
    float n10 = dot( grad2(i + vec2(1.0, 0.0)), f - vec2(1.0, 0.0) );
    float n01 = dot( grad2(i + vec2(0.0, 1.0)), f - vec2(0.0, 1.0) );
    float n11 = dot( grad2(i + vec2(1.0, 1.0)), f - vec2(1.0, 1.0) );
    return mix( mix(n00, n10, w.x), mix(n01, n11, w.x), w.y );
}

const mat2 ROT = mat2( 0.87, 0.50, -0.50, 0.87 );   // about 30 degrees a step

void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    vec2 p = 5.0*fragCoord/iResolution.y;
    float h = 0.0;
    float amp = 0.5;
    for( int k=0; k<4; k++ )
    {
        h += amp*gnoise( p );
        p = 2.03*ROT*p;
        amp *= 0.5;
    }
    h = 0.5 + 0.9*h;

    vec3 sand = vec3(0.86, 0.78, 0.56);
    vec3 rock = vec3(0.42, 0.36, 0.30);
    vec3 snow = vec3(0.97, 0.97, 1.00);
    vec3 col = mix( sand, rock, smoothstep(0.35, 0.55, h) );
    col = mix( col, snow, smoothstep(0.62, 0.70, h) );
    fragColor = vec4( col, 1.0 );
}
