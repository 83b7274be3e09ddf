// grid: the distance to the nearest integer as min(fract(x), 1 - fract(x)) in a
// helper, the test as a ternary on the smaller of the two.
float edge_distance(in float x)
{
    float f = fract(x);
    return min(f, 1.0 - f);
}

float shade(vec2 uv)
{
    return min(edge_distance(uv.s), edge_distance(uv.t)) < 0.05 ? 1.0 : 0.0;
}
