// checker: nested if/else with early returns, deciding the s half first and the
// t half inside each branch.
float shade(vec2 uv)
{
    if (fract(uv.s) < 0.5) {
        if (fract(uv.t) < 0.5)
            return 1.0;
        return 0.0;
    } else {
        if (fract(uv.t) < 0.5)
            return 0.0;
    }
    return 1.0;
}
