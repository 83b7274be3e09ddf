// Domain-warped value-noise fBm "clouds" with the sin-dot hash, in the usual Shadertoy fbm style.
float hash( vec2 p )
{
    return fract(sin(dot(p, vec2(127.1,311.7)))*43758.5453);
}

float noise( in vec2 p )
{
    vec2 i = floor( p );
    vec2 f = fract( p );
    vec2 u = f*f*(3.0-2.0*f);
    return mix( mix( hash( i + vec2(0.0,0.0) ), hash( i + vec2(1.0,0.0) ), u.x),
                mix( hash( i + vec2(0.0,1.0) ), hash( i + vec2(1.0,1.0) ), u.x), u.y);
}

#define OCTAVES 5

float fbm( vec2 p )
{
    float v = 0.0;
    float a = 0.5;
    for( int i=0; i<OCTAVES; i++ )
    {
        v += a*noise( p );
        p = vec2( 1.6*p.x + 1.2*p.y, -1.2*p.x + 1.6*p.y ) + vec2(3.1, 1.7); // rotate, scale, shift
        a *= 0.5;
    }
    return v;
}

void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    vec2 uv = fragCoord/iResolution.y;
    vec2 q = vec2( fbm( uv*3.0 + 0.05*iTime ), fbm( uv*3.0 + vec2(5.2,1.3) ) );
    float f = fbm( uv*3.0 + 2.0*q );

    vec3 col = mix( vec3(0.1,0.3,0.6), vec3(0.95,0.95,1.0), smoothstep(0.3, 0.8, f) );
    col = mix( col, vec3(0.6,0.4,0.3), 0.4*q.x*q.x );
    fragColor = vec4( col, 1.0 );
}
