// Polar flower petals with a rainbow hue; the terse "mainImage( out vec4 O, vec2 U )" Shadertoy style (no "in").
void mainImage( out vec4 O, vec2 U )
{
    vec2 R = iResolution.xy,
         p = fract( ( U+U - R ) / R.y + .5 ) * 2. - 1.;   // one flower per tile
    float a = atan(p.y, p.x), r = length(p),
          f = .55 + .25*cos(6.*a + iTime) * cos(2.*a);
    O = vec4( smoothstep(.01, -.01, r - f) );
    O.rgb *= .5 + .5*cos( a*3. + r*4. + vec3(0,2.1,4.2) );
    O.a = 1.;
}
