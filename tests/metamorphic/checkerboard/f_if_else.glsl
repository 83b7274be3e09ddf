// checkerboard: if/else on the column's parity with early returns, the row's
// parity tested inside with the operands swapped (1.0 <= ...).
float shade(vec2 uv)
{
    float row_odd = mod(floor(uv.t), 2.0);
    if (mod(floor(uv.s), 2.0) < 1.0) {
        if (1.0 <= row_odd)
            return 1.0;
        return 0.0;
    }
    if (row_odd < 1.0)
        return 1.0;
    return 0.0;
}
