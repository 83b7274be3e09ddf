// tiles: the tile interior as a centred window max(|f - 0.5|) < 0.45 and the
// tone by a ternary on bool parities compared with ==.
vec3 shade(vec2 uv)
{
    vec2 p = uv * 2.0;
    vec2 d = abs(fract(p) - 0.5);
    bool even_x = mod(floor(p.x), 2.0) < 1.0;
    bool even_y = mod(floor(p.y), 2.0) < 1.0;
    vec3 tile = even_x == even_y ? vec3(0.90, 0.88, 0.80) : vec3(0.20, 0.30, 0.55);
    return max(d.x, d.y) < 0.45 ? tile : vec3(0.45, 0.43, 0.40);
}
