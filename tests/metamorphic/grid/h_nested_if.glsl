// grid: nested if/else deciding s first, then t, with mod(x + 0.05, 1.0)
// measuring the shifted position and the comparison the other way (0.1 > ...).
float shade(vec2 uv)
{
    if (0.1 > mod(uv.s + 0.05, 1.0)) {
        return 1.0;
    } else {
        if (0.1 > mod(uv.t + 0.05, 1.0))
            return 1.0;
        else
            return 0.0;
    }
}
