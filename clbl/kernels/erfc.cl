/* erfc and the Gaussian CDF on lanes, one exp each (docs/primitives.md, "erfc on lanes").
 *
 * erfc(y) = exp(-y^2) Q(y) for y >= 0, Q(y) = exp(y^2) erfc(y) the scaled complementary error
 * function.  With t = 1 / (1 + y/2), Q(y) = t R(t), R the degree-9 polynomial that
 * bench/erfc_fit.py fits for relative error 2.2e-8 on every y >= 0 (t in [0.16, 1]; exp(-y^2)
 * underflows before t leaves it).  Negative arguments reflect: erfc(-y) = 2 - erfc(y).
 * Measured in float32 (against math.erfc, tests/test_primitives.py): |error| <= 4e-7 for all
 * x; relative 1.6e-6 on [0, 4] and 1.3e-5 on [0, 9], which is the rounding of y^2 in
 * exp(-y^2), not the fit.  PoCL's own erfc on float16 lanes costs about 7 ns a call here,
 * this one division, nine multiply-adds and an exp (bench/primitives.py). */
#ifndef CLBL_ERFC_CL
#define CLBL_ERFC_CL

/* Q(y) = exp(y^2) erfc(y), y >= 0 */
inline lanef clbl_erfcx(lanef y)
{
    lanef t = 1.0f / (1.0f + 0.5f * y);
    lanef r = 1.085941429e-02f;
    r = r * t - 1.156907849e-01f;
    r = r * t + 4.116050542e-01f;
    r = r * t - 6.476259538e-01f;
    r = r * t + 4.033158219e-01f;
    r = r * t - 8.908549634e-02f;
    r = r * t + 2.225088597e-01f;
    r = r * t + 2.392569463e-01f;
    r = r * t + 2.827883611e-01f;
    r = r * t + 2.820677559e-01f;
    return t * r;
}

inline lanef clbl_erfc_lanes(lanef x)
{
    lanef y = fabs(x);
    lanef v = exp(-y * y) * clbl_erfcx(y);
    return select(v, 2.0f - v, x < 0.0f);
}

/* Phi(z), the standard normal CDF, given e = exp(-z^2 / 2) (which the caller needs anyway for
 * the density): Phi(z) = erfc(-z / sqrt2) / 2, and exp(-(z / sqrt2)^2) is e. */
inline lanef clbl_phi_lanes(lanef z, lanef e)
{
    lanef h = 0.5f * e * clbl_erfcx(fabs(z) * M_SQRT1_2_F);
    return select(h, 1.0f - h, z > 0.0f);
}

#endif /* CLBL_ERFC_CL */
