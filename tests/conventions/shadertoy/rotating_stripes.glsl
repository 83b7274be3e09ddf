// Scrolling stripes that turn with time and the mouse; beginner-tutorial Shadertoy style, the rotation written out with sin/cos.
void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    // normalized pixel coordinates (from 0 to 1), centred and aspect-corrected
    vec2 uv = fragCoord/iResolution.xy;
    vec2 mouse = iMouse.xy/iResolution.xy;
    vec2 p = uv - 0.5;
    p.x *= iResolution.x/iResolution.y;

    // rotate
    float angle = 0.3*iTime + 3.0*mouse.x;
    float c = cos(angle);
    float s = sin(angle);
    p = vec2(c*p.x - s*p.y, s*p.x + c*p.y);

    // stripes whose duty cycle follows mouse.y
    float duty = mix(0.3, 0.7, mouse.y);
    float stripe = step(duty, fract(p.x*12.0 - iTime));
    vec3 col = mix(vec3(0.1,0.15,0.4), vec3(1.0,0.85,0.35), stripe);

    // thin cross-stripes, darkening
    col *= 0.7 + 0.3*step(0.5, fract(p.y*4.0));

    fragColor = vec4(col,1.0);
}
