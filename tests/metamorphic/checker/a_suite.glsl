// checker: a black-and-white checkerboard of unit squares in texture space.
// ss and tt are 1 on the second half of each unit interval of s and t
// (floor(s + 0.5) - floor(s)); the checker is their XNOR written
// arithmetically, as in Dorn et al. 2015.  One band-limiting candidate: a
// separable piecewise subprogram of s and t (the four floors inside it),
// band-limited exactly for the separable footprint.
float shade(vec2 uv)
{
    float ss = floor(uv.s + 0.5) - floor(uv.s);
    float tt = floor(uv.t + 0.5) - floor(uv.t);
    return ss * tt + (1.0 - ss) * (1.0 - tt);
}
