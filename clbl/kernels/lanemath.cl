/* Lane math without library calls where PoCL's are slow on float16 lanes
 * (docs/primitives.md): erfc and the Gaussian CDF, exp of a non-positive argument, cos.
 *
 * erfc and the Gaussian CDF, one exp each ("erfc on lanes").
 *
 * erfc(y) = exp(-y^2) Q(y) for y >= 0, Q(y) = exp(y^2) erfc(y) the scaled complementary error
 * function.  With t = 1 / (1 + y/2), Q(y) = t R(t), R the degree-9 polynomial that
 * bench/erfc_fit.py fits for relative error 2.2e-8 on every y >= 0 (t in [0.16, 1]; exp(-y^2)
 * underflows before t leaves it).  Negative arguments reflect: erfc(-y) = 2 - erfc(y).
 * Measured in float32 (against math.erfc, tests/test_primitives.py): |error| <= 4e-7 for all
 * x; relative 1.6e-6 on [0, 4] and 1.3e-5 on [0, 9], which is the rounding of y^2 in
 * exp(-y^2), not the fit.  PoCL's own erfc on float16 lanes costs about 7 ns a call here,
 * this one division, nine multiply-adds and an exp (bench/primitives.py). */
#ifndef CLBL_LANEMATH_CL
#define CLBL_LANEMATH_CL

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

#if CLBL_LANES == 1
#define CLBL_AS_LANEF as_float
#else
#define CLBL_LM_PASTE2(a, b) a##b
#define CLBL_LM_PASTE(a, b) CLBL_LM_PASTE2(a, b)
#define CLBL_AS_LANEF CLBL_LM_PASTE(as_float, CLBL_LANES)
#endif

/* round to the nearest integer (ties to even) by adding and removing 1.5 * 2^23: exact for
 * |x| < 2^22, and two additions where floor and rint cost four multiply-adds on lanes */
#define CLBL_ROUND_MAGIC 12582912.0f
inline lanef clbl_round_lanes(lanef x) { return (x + CLBL_ROUND_MAGIC) - CLBL_ROUND_MAGIC; }

/* exp(x) for x <= 0, inline: x = k ln2 + r with k = round(x / ln2) and |r| <= ln2 / 2 (ln2 in
 * two parts, the first exact times k), e^r by its degree-7 Taylor polynomial (relative error
 * < 4e-9 on that range), 2^k from its exponent bits.  Below -87, exp underflows float32's
 * normal range: the result is held at exp(-87) = 1.6e-38.  Measured against numpy float64:
 * relative error 9e-8 (tests/test_primitives.py bounds it by 3e-7).  PoCL's exp is a
 * library call (0.68 ns on float16 lanes, and the lane state is spilled around it). */
inline lanef clbl_exp_neg(lanef x)
{
    x = fmax(fmin(x, (lanef)(0.0f)), (lanef)(-87.0f));
    lanef k = clbl_round_lanes(x * 1.4426950408889634f);
    lanef r = (x - k * 0.693359375f) + k * 2.12194440e-4f;
    lanef p = 1.0f / 5040.0f;
    p = p * r + 1.0f / 720.0f;
    p = p * r + 1.0f / 120.0f;
    p = p * r + 1.0f / 24.0f;
    p = p * r + 1.0f / 6.0f;
    p = p * r + 0.5f;
    p = p * r + 1.0f;
    p = p * r + 1.0f;
    return p * CLBL_AS_LANEF((convert_lanei(k) + 127) << 23);
}

/* cos(a), inline, for |a| < 2^12 pi/2 (6434; larger arguments lose the reduction's accuracy):
 * a = q pi/2 + r with q = round(2a / pi), pi/2 in three parts (Cody-Waite: the first two
 * exact times q), |r| <= pi/4; cos or sin of r by Taylor polynomials (degree 10 and 9,
 * error < 2e-9 there), picked and signed by q mod 4.  Measured against numpy float64:
 * |error| 8e-8 for |a| <= 200, as PoCL's cos (9e-8; the test bounds it by 4e-7). */
inline lanef clbl_cos_lanes(lanef a)
{
    lanef q = clbl_round_lanes(a * 0.6366197723675814f);
    lanef r = ((a - q * 1.5703125f) - q * 4.838705063e-04f) - q * -4.371138829e-08f;
    lanef r2 = r * r;
    lanef c = -1.0f / 3628800.0f;
    c = c * r2 + 1.0f / 40320.0f;
    c = c * r2 - 1.0f / 720.0f;
    c = c * r2 + 1.0f / 24.0f;
    c = c * r2 - 0.5f;
    c = c * r2 + 1.0f;
    lanef s = 1.0f / 362880.0f;
    s = s * r2 - 1.0f / 5040.0f;
    s = s * r2 + 1.0f / 120.0f;
    s = s * r2 - 1.0f / 6.0f;
    s = (s * r2) * r + r;
    lanei n = convert_lanei(q);
    lanef v = select(c, s, (n & 1) != 0);
    return select(v, -v, ((n + 1) & 2) != 0);
}

#endif /* CLBL_LANEMATH_CL */
