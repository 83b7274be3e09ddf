// circles1: the squares as pow(x, 2.0), a common way to write x^2, and the
// inside test as one minus the outside step.
float shade(vec2 uv)
{
    float ss = fract(10.0 * uv.s) - 0.5;
    float tt = fract(10.0 * uv.t) - 0.5;
    return 1.0 - step(0.2, pow(abs(ss), 2.0) + pow(abs(tt), 2.0));
}
