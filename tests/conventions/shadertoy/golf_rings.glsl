// Wobbling concentric colour rings, written in the terse code-golf style of Shadertoy's one-tweet shaders.
#define T iTime
#define R iResolution
#define S(a,b,t) smoothstep(a,b,t)
#define C(x) (.5+.5*cos(x))
void mainImage(out vec4 O, in vec2 U)
{
    vec2 p = (2.*U - R.xy)/R.y;
    float l = length(p), a = atan(p.y, p.x),
          r = S(.35, .6, abs(fract(l*5. - T*.5 + .15*sin(a*5. + T)) - .5)*2.);
    O = vec4(r*C(T + l*3. + vec3(0,2,4)), 1);
}
