// dots: the squared distance dot(d, d) against the squared radius 0.1225, by
// step (1 where 0.1225 >= dot(d, d)).
float shade(vec2 uv)
{
    vec2 d = fract(uv * 4.0) - 0.5;
    return step(dot(d, d), 0.1225);
}
