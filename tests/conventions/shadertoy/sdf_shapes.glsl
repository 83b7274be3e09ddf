// A circle and a box, smoothly merged, shown as distance bands; commented 2-D SDF style of Inigo Quilez's Shadertoy shaders.
// The AA switch supersamples inside the shader (set it to 2 for a 2x2 grid).

#define AA 1

// exact signed distance to a circle of radius r
float sdCircle( in vec2 p, in float r )
{
    return length(p) - r;
}

// exact signed distance to a box of half-size b
float sdBox( in vec2 p, in vec2 b )
{
    vec2 d = abs(p) - b;
    return length(max(d,0.0)) + min(max(d.x,d.y),0.0);
}

// polynomial smooth minimum
float smin( float a, float b, float k )
{
    float h = clamp( 0.5 + 0.5*(b-a)/k, 0.0, 1.0 );
    return mix( b, a, h ) - k*h*(1.0-h);
}

float map( in vec2 p )
{
    float t = 0.25*sin(iTime);
    return smin( sdCircle(p-vec2(-0.4+t,0.0), 0.35), sdBox(p-vec2(0.45,0.1), vec2(0.3,0.2)), 0.15 );
}

void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    vec3 tot = vec3(0.0);
#if AA>1
    for( int m=0; m<AA; m++ )
    for( int n=0; n<AA; n++ )
    {
        vec2 o = vec2(float(m),float(n)) / float(AA) - 0.5;
        vec2 p = (2.0*(fragCoord+o)-iResolution.xy)/iResolution.y;
#else
        vec2 p = (2.0*fragCoord-iResolution.xy)/iResolution.y;
#endif
        float d = map(p);

        // colour: orange outside, blue inside, with distance bands
        vec3 col = (d>0.0) ? vec3(0.9,0.6,0.3) : vec3(0.65,0.85,1.0);
        col *= 1.0 - exp(-6.0*abs(d));
        col *= 0.8 + 0.2*cos(120.0*d);
        col = mix( col, vec3(1.0), 1.0-smoothstep(0.0,0.015,abs(d)) );

        // the distance at the mouse, as a circle
        vec2 m = (2.0*iMouse.xy-iResolution.xy)/iResolution.y;
        col = mix( col, vec3(1.0,1.0,0.0), 1.0-smoothstep(0.0,0.01,abs(length(p-m)-abs(map(m)))-0.004) );
        tot += col;
#if AA>1
    }
    tot /= float(AA*AA);
#endif
    fragColor = vec4(tot,1.0);
}
