// stripes: the comparison with its operands swapped (0.3 > fract) and the
// frequency and duty cycle as named constants.
const float FREQUENCY = 4.0;
const float DUTY = 0.3;

float shade(vec2 uv)
{
    return DUTY > fract(FREQUENCY * uv.t) ? 1.0 : 0.0;
}
