// rings: the radius from scalar components, sqrt(x*x + y*y), and the square
// wave as 0.5 - 0.5 sign(sin(2 pi r)) (negative on the outer half of a ring).
float shade(vec2 uv)
{
    float r = 3.0 * sqrt(uv.x * uv.x + uv.y * uv.y);
    return 0.5 - 0.5 * sign(sin(6.28318530718 * r));
}
