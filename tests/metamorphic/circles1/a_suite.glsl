// circles1: a tiling of white discs on black, ten per texture unit in each
// direction.  ss, tt are the offsets from the cell centre; a pixel is white
// where ss^2 + tt^2 <= 0.2 ... written step(ss*ss + tt*tt, 0.2) as in Dorn et
// al. 2015 (GLSL step(edge, x) is 1 where x >= edge).  Two candidates: ss^2 +
// tt^2 as one piecewise subprogram of s and t (its fracts and squares inside
// it, blurred exactly), and the step.
float shade(vec2 uv)
{
    float ss = fract(10.0 * uv.s) - 0.5;
    float tt = fract(10.0 * uv.t) - 0.5;
    return step(ss * ss + tt * tt, 0.2);
}
