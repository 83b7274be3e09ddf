"""Helpers every band-limited primitive shares, and the error function the shading languages
lack, written once in the library notation (clbl.library.dsl).

The ramps R_j(u) = E[(u − e)₊^j] of each kernel (the blur of the truncated power t₊^j) are
inlined where they are used: R_j is evaluated in local coordinates around each breakpoint,
which keeps float32 accurate where Heckbert's global antiderivatives cancel (docs/primitives.md).
"""

from __future__ import annotations

import math

from clbl.library import dsl
from clbl.library.dsl import call, exp, fabs, floor, fmax, fmin, horner, ipow, lift, sel, sin
from clbl.library.registry import function, intrinsic
from clbl.library.spec import SQRT3, SQRT6, TINY_W, Filter

INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
SQRT1_2 = math.sqrt(0.5)


def safe_w(w):
    """w where w > 1e-7, else 1 (keeps the discarded branch finite)."""
    return sel(w <= TINY_W, 1.0, w)


def pick(exact, blurred, w):
    """f(x) exactly where w <= 1e-7, the blurred value elsewhere."""
    return sel(w <= TINY_W, exact, blurred)


def ramp_poly(u, w, j: int):
    """E[(u − e)^j] for any zero-mean kernel of variance w², j <= 3."""
    return (lift(1.0), u, u * u + w * w, u * u * u + 3.0 * u * w * w)[j]


def ramp_gauss(u, w, j: int):
    """Partial moments of N(u, w²): Φ and φ at z = u / w (one exp serves both); Φ alone, by
    its polynomial (``clbl_cdf``), where no density is wanted (j = 0: a step)."""
    z = u / w
    if j == 0:
        return call("clbl_cdf", z)
    e = exp(-0.5 * z * z)
    big_p = call("phi", z, e)
    p = INV_SQRT_2PI * e
    w2 = w * w
    return (big_p, u * big_p + w * p, (u * u + w2) * big_p + u * w * p,
            (u * u * u + 3.0 * u * w2) * big_p + (u * u + 2.0 * w2) * w * p)[j]


def ramp_box(u, w, j: int):
    """(u + a)^(j+1) / (2a(j+1)) inside |u| < a; 0 left of it, the moments right of it."""
    a = SQRT3 * w
    inside = ipow(u + a, j + 1) / ((2.0 * (j + 1)) * a)
    return sel(u <= -a, 0.0, sel(u < a, inside, ramp_poly(u, w, j)))


def ramp_tent(u, w, j: int):
    """[(u + T)^(j+2) − 2u₊^(j+2)] / ((j+1)(j+2)T²) inside |u| < T."""
    t = SQRT6 * w
    inside = (ipow(u + t, j + 2) - 2.0 * ipow(fmax(u, 0.0), j + 2)) / (float((j + 1) * (j + 2)) * t * t)
    return sel(u <= -t, 0.0, sel(u < t, inside, ramp_poly(u, w, j)))


RAMPS = {"gauss": ramp_gauss, "box": ramp_box, "tent": ramp_tent}
#: the support half-width per unit w of the bounded filters (the Gaussian's is unbounded)
HALF_WIDTH = {f.value: f.half_width for f in (Filter.BOX, Filter.TENT)}


def clip01(v, x, h):
    """f = 0 left of 0 and 1 right of 1: exact outside the support of half-width h."""
    return sel(x - h >= 1.0, 1.0, sel(x + h <= 0.0, 0.0, v))


def sinc(u):
    """sin u / u (1 − u²/6 near 0)."""
    small = fabs(u) < 1e-3
    s = sel(small, 1.0, u)
    return sel(small, 1.0 - u * u * (1.0 / 6.0), sin(s) / s)


def sinhc(u):
    """sinh u / u: its Taylor series to u⁸ below |u| = 0.5 (truncation < 3e-11), (e^u − e^−u) / 2u
    above, where it does not cancel (no target's sinh is trusted for small u: GLSL's may be
    that difference itself)."""
    u2 = u * u
    series = 1.0 + u2 * (1.0 / 6.0 + u2 * (1.0 / 120.0 + u2 * (1.0 / 5040.0 + u2 * (1.0 / 362880.0))))
    small = fabs(u) < 0.5
    s = sel(small, 1.0, u)
    return sel(small, series, (0.5 * (exp(s) - exp(-s))) / s)


# ---- erfc and the normal CDF --------------------------------------------------------------
# OpenCL has erfc, and clbl's lane form (kernels/lanemath.cl: one exp for the CDF and the
# density, bench/primitives.py); GLSL, HLSL and WGSL have none, so they use this one:
#   |x| < 0.84375: erf(x) = x P(x²), P the degree-6 Chebyshev interpolant of erf(√s)/√s on
#     [0, 0.84375²] (relative error 1.3e-10), erfc = 1 − erf;
#   above: erfc(z) = t exp(−z² + G(t)), t = 1/(1 + z/2), G the degree-10 Chebyshev interpolant
#     of log(erfc(z)/t) + z² on [0.84375, 12] (absolute error 2.7e-10 in the exponent);
#     exp(−z²) is split as exp(−h²) exp(−(z − h)(z + h)) with h = z rounded down to 1/256
#     (h² exact) and exp(−h²) range-reduced, so the tail keeps its relative accuracy.
# Measured in float32 (GLSL on Mesa llvmpipe, WGSL and HLSL on lavapipe; tests/test_library.py):
# erf 1.4e-7, erfc 1.6e-7 absolute over all x; erfc relative 5.7e-7 for 0 < x <= 9.
ERF_SPLIT = 0.84375
_ERF_P = (8.889625952e-05, -8.255120994e-04, 5.210120417e-03, -2.686276842e-02,
          1.128375164e-01, -3.761263713e-01, 1.128379167e+00)
_ERFC_G = (2.282601824e-01, -7.603020023e-01, 7.885750760e-01, -4.156824541e-02,
           -2.739249627e-01, -7.568895246e-03, -1.352749626e-01, 9.394330913e-02,
           3.736251506e-01, 1.000099263e+00, -1.265515191e+00)
LN2_HI, LN2_LO = 0.693359375, -2.12194440e-4  # ln 2 = HI + LO, HI exact times any small k

# 2^k for an integer-valued float k in [-126, 127], from its exponent bits
intrinsic("exp2i", 1,
          opencl="CLBL_AS_LANEF((convert_lanei({0}) + 127) << 23)",
          glsl="intBitsToFloat((int({0}) + 127) << 23)",
          hlsl="asfloat((int({0}) + 127) << 23)",
          wgsl="bitcast<f32>((i32({0}) + 127) << 23u)")
# Φ(z) given e = exp(−z²/2): OpenCL's lane form reuses e, the others call clbl_phi
intrinsic("phi", 2, fallback="clbl_phi", opencl="clbl_phi_lanes", glsl=None, hlsl=None, wgsl=None)


def _erf_series(x):
    return x * horner(x * x, _ERF_P)


def _exp_reduced(a):
    """exp(a), −150 <= a <= 0, to a few ulp (a GPU's exp(a) may be exp2(a log2 e), whose
    rounded product costs |a|·2⁻²⁴): a = k ln2 + r, 2^k in two halves, each a normal float."""
    k = floor(a * (1.0 / math.log(2.0)) + 0.5)
    r = (a - k * LN2_HI) - k * LN2_LO
    k1 = floor(0.5 * k)
    return exp(r) * call("exp2i", k1) * call("exp2i", k - k1)


@function("clbl_erfc", "x")
def _erfc(x):
    """erfc(x), float32 to 2e-7 absolute, relative in the tail."""
    z = fmin(fabs(x), 12.0)  # erfc(12) = 1e-64 underflows to 0
    t = 1.0 / (1.0 + 0.5 * z)
    h = floor(z * 256.0) * (1.0 / 256.0)
    tail = t * (_exp_reduced(-h * h) * exp(horner(t, _ERFC_G) - (z - h) * (z + h)))
    return sel(fabs(x) < ERF_SPLIT, 1.0 - _erf_series(x), sel(x < 0.0, 2.0 - tail, tail))


@function("clbl_erf", "x")
def _erf(x):
    """erf(x), float32 to 2e-7 absolute."""
    tail = 1.0 - call("clbl_erfc", fabs(x))
    return sel(fabs(x) < ERF_SPLIT, _erf_series(x), sel(x < 0.0, -tail, tail))


# Φ alone, for a Gaussian step, which wants no density: Φ(z) = ½ + z R(2z²/c² − 1) on z clamped
# to [−c, c], c = 5, R of degree 12 fitted by bench/phi_fit.py for equal ripple in the absolute
# error: 1.6e-7 in float64, 2.5e-7 in float32 inside the clip, and exactly 0 and 1 beyond it
# (so 2.9e-7 = Φ(−5) at the clip itself).  Thirteen multiply-adds and two selects, no exp, no division: the lane erfc's form costs an exp and a
# division, the other targets' two exps (docs/primitives.md, "Φ alone").
CDF_CLIP = 5.0
_CDF_R = (6.087256283e-04, -1.613266432e-03, 1.722805366e-03, -2.685572224e-03,
          6.410502814e-03, -1.116434146e-02, 1.640217878e-02, -2.326865201e-02,
          3.144217126e-02, -4.044260745e-02, 5.152052241e-02, -7.029628062e-02,
          1.413637876e-01)


@function("clbl_cdf", "z")
def _cdf(z):
    """Φ(z), the standard normal CDF, float32 to 2.9e-7 absolute (not relative in the tails:
    a ramp, which needs them, takes :func:`_phi`)."""
    c = fmin(fmax(z, -CDF_CLIP), CDF_CLIP)
    t = c * c * (2.0 / (CDF_CLIP * CDF_CLIP)) - 1.0
    near = fmin(fmax(0.5 + c * horner(t, _CDF_R), 0.0), 1.0)
    # exactly 0 and 1 beyond the clip (the polynomial ends 2.9e-7 short): a small footprint's
    # steps are the shader's own, and the moments' variances, which cancel, see no rounding
    return sel(z >= CDF_CLIP, 1.0, sel(z <= -CDF_CLIP, 0.0, near))


@function("clbl_phi", "z", "e")
def _phi(z, e):
    """Φ(z) = erfc(−z/√2) / 2 (e, the density's exp, is for targets that can reuse it)."""
    return 0.5 * call("clbl_erfc", -z * SQRT1_2)


__all__ = ["RAMPS", "HALF_WIDTH", "safe_w", "pick", "clip01", "sinc", "sinhc", "dsl"]
