// step: a black-and-white plane, white where s >= 0 and black elsewhere, the
// simplest of Dorn et al. 2015's shaders: one band-limiting candidate, the step.
float shade(vec2 uv)
{
    return step(0.0, uv.s);
}
