// Graph paper: fine and coarse grid lines, axes and a clock ring from iDate/iFrame; a Shadertoy "debug grid" overlay style.
float gridLine( vec2 p, float spacing, float width )
{
    vec2 g = abs(fract(p/spacing - 0.5) - 0.5)*spacing;   // distance to the nearest line
    return 1.0 - smoothstep(0.0, width, min(g.x, g.y));
}

void mainImage( out vec4 fragColor, in vec2 fragCoord )
{
    vec2 p = 4.0*(fragCoord - 0.5*iResolution.xy)/iResolution.y;

    vec3 col = vec3(0.98, 0.97, 0.92);
    col = mix(col, vec3(0.65, 0.78, 0.92), gridLine(p, 0.25, 0.015));
    col = mix(col, vec3(0.3, 0.5, 0.8), gridLine(p, 1.0, 0.03));
    col = mix(col, vec3(0.8, 0.2, 0.2), 1.0 - smoothstep(0.0, 0.04, min(abs(p.x), abs(p.y))));

    // a ring whose radius follows the seconds of the clock, blinking every 30 frames
    float sec = mod(iDate.w, 60.0);
    int f = iFrame/30;
    float blink = float(f - 2*(f/2));
    float ring = abs(length(p) - 0.5 - sec/30.0);
    col = mix(col, vec3(0.1, 0.6, 0.3), (0.5 + 0.5*blink)*(1.0 - smoothstep(0.02, 0.05, ring)));

    fragColor = vec4(col, 1.0);
}
