"""Band-limited primitives: f̂(x, w) = ∫ f(x − e) k(e; w) de, numpy float64 references.

Each primitive blurs one builtin f with a zero-mean kernel k whose standard deviation is w
(variance-matched, docs/method.md section 2): ``gauss`` (σ = w), ``box`` (uniform, half-width
a = √3·w, total width 2√3·w) and ``tent`` (triangle, half-width T = √6·w).  The device
functions ``clbl_bl_<fn>_<kernel>`` are written once in clbl/library/primitives.py with the same
formulas and printed to every target, so they agree with these to float32 rounding.

Conventions shared by every primitive: elementwise with numpy broadcasting; ``w <= 1e-7``
(float32's 1e-7, including 0 and negative w) returns f(x) exactly (the blurred branch runs on
a safe w, so nothing divides by zero); bounded and periodic f tend to their mean as w grows.
Measured float32 (OpenCL, PoCL) against these references: ≤ 1.5e-6 absolute on x ∈ [−3.7, 3.7]
(fract: |x| ≤ 1000), w ∈ [1e-3, 3] (exp, pown: relative); unbounded abs is relative for huge w.

How the formulas are evaluated (float32 accuracy, not only the math):

- Piecewise polynomials (abs, sign, step0, sat, smooth) are written in the *truncated-power*
  basis: f = p(t) + Σ c_ij (t − b_i)₊^j, so f̂ = p̂(x) + Σ c_ij R_j(x − b_i) with the kernel's
  ramp R_j(u) = E[(u − e)₊^j].  R_j is evaluated in local coordinates u around each breakpoint,
  which avoids the catastrophic cancellation of Heckbert's global antiderivatives when w is
  small.  Beyond a kernel's support R_j is exactly 0 or the polynomial moment form.
- For wide kernels (half-width ≥ 1) sat and smooth switch to Heckbert's repeated integration
  with piecewise antiderivatives (box: [F₁(x+a) − F₁(x−a)]/2a; tent: [F₂(x+T) − 2F₂(x) +
  F₂(x−T)]/T²), which is well conditioned there; the Gaussian uses Gauss–Legendre quadrature
  of f̂ = ∫₀¹ f'(t) Φ((x − t)/w) dt with 5 nodes (error < 5e-11 for sat, < 3e-9 for smooth, w ≥ 1).
- fract is 1-periodic, so x is first reduced to r = x − rint(x) ∈ [−½, ½] (exact in binary
  floating point); see :func:`fract_blur` for the truncation rule of the Gaussian.

docs/method.md formulas checked: the primitive rows of section 3's table (powers, exp, sin/cos, |x|,
sign, step, saturate, the fract series) and the fract F₁/F₂ antiderivatives are correct
(tests/test_primitives.py compares them with these functions and all of these with brute-force
convolution); as literally written they are badly conditioned in float32 (see above).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from clbl.ir.evaluate import BL_PRIMITIVES
from clbl.library.spec import (DEFAULT_KERNEL, FNS, FRACT_SWITCH_W, FRACT_TERMS, KERNELS,  # noqa: F401
                               FLT_MAX, SQRT3, SQRT6, TINY_W, Filter, gauss_legendre01,
                               primitive_name)

FALLBACKS: dict[tuple[str, str], str] = {}  # every (fn, kernel) has an exact closed form

_erfc = np.vectorize(math.erfc, otypes=[np.float64])


@dataclass(frozen=True)
class Primitive:
    """One band-limited primitive: ``numpy(x, w[, n])`` (noise: ``numpy(p, w, *scalars)``, see
    clbl.bandlimit.noise), the float64 reference of the device library's function
    :meth:`device_name` (clbl/library)."""

    name: str
    fn: str
    kernel: str
    numpy: Callable
    extra_int_arg: bool = False
    tolerance: float = 1e-4
    note: str = ""
    relative: bool = False  # tolerance is relative to max(1, |f̂|) (exp, pown)
    vector_args: bool = False  # scalar (x, w); the noise primitives (bandlimit/noise.py) take vec2s

    def device_name(self, n: int | None = None) -> str:
        """The device-library function (pown: of the constant exponent n)."""
        from clbl.library.primitives import function_name

        return function_name(self.name, n)


def half_width(w, kernel: str):
    """Support half-width of the variance-matched kernel: box √3·w, tent √6·w (gauss: none)."""
    if kernel == Filter.GAUSS:
        raise KeyError(kernel)  # (unbounded)
    return Filter(kernel).half_width * w


# ---- ramps R_j(u) = E[(u − e)₊^j], the blur of the truncated power t₊^j -------------------

def ramp_poly(u, w, j: int):
    """E[(u − e)^j] for any zero-mean kernel of variance w², j ≤ 3."""
    return (np.ones_like(u), u, u * u + w * w, u ** 3 + 3.0 * u * w * w)[j]


def ramp_gauss(u, w, j: int):
    """Partial moments of N(u, w²): E[X^j; X > 0] with Φ, φ at z = u/w."""
    z = u / w
    big_p = 0.5 * _erfc(-z / math.sqrt(2.0))
    p = np.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)
    w2 = w * w
    return (big_p, u * big_p + w * p, (u * u + w2) * big_p + u * w * p,
            (u ** 3 + 3.0 * u * w2) * big_p + (u * u + 2.0 * w2) * w * p)[j]


def ramp_box(u, w, j: int):
    """(u + a)^(j+1) / (2a(j+1)) inside |u| < a; 0 left of it, moments right of it."""
    a = SQRT3 * w
    inside = (u + a) ** (j + 1) / (2.0 * (j + 1) * a)
    return np.where(u <= -a, 0.0, np.where(u < a, inside, ramp_poly(u, w, j)))


def ramp_tent(u, w, j: int):
    """[(u + T)^(j+2) − 2u₊^(j+2)] / ((j+1)(j+2)T²) inside |u| < T (Heckbert, local)."""
    t = SQRT6 * w
    inside = ((u + t) ** (j + 2) - 2.0 * np.maximum(u, 0.0) ** (j + 2)) / ((j + 1) * (j + 2) * t * t)
    return np.where(u <= -t, 0.0, np.where(u < t, inside, ramp_poly(u, w, j)))


RAMPS = {"gauss": ramp_gauss, "box": ramp_box, "tent": ramp_tent}


def tail(u, w, kernel: str):
    """P(e > u) = R_0(−u): kernel mass beyond u."""
    return RAMPS[kernel](-u, w, 0)


# ---- Heckbert repeated integration (wide compact kernels) -------------------------------

def box_filter(f1, x, w):
    """[F₁(x + a) − F₁(x − a)] / 2a, F₁ = ∫f."""
    a = SQRT3 * w
    return (f1(x + a) - f1(x - a)) / (2.0 * a)


def tent_filter(f2, x, w):
    """[F₂(x + T) − 2F₂(x) + F₂(x − T)] / T², F₂ = ∫∫f."""
    t = SQRT6 * w
    return (f2(x + t) - 2.0 * f2(x) + f2(x - t)) / (t * t)


def _pieces(t, inner, right):
    """0 for t < 0, inner(t) on [0, 1], right(t) for t > 1."""
    return np.where(t < 0.0, 0.0, np.where(t > 1.0, right(t), inner(t)))


def sat_f1(t):
    """∫clamp: 0; t²/2; t − ½."""
    return _pieces(t, lambda s: 0.5 * s * s, lambda s: s - 0.5)


def sat_f2(t):
    """∫∫clamp: 0; t³/6; t²/2 − t/2 + 1/6."""
    return _pieces(t, lambda s: s ** 3 / 6.0, lambda s: 0.5 * s * s - 0.5 * s + 1.0 / 6.0)


def smooth_s1(t):
    """∫smoothstep: 0; t³ − t⁴/2; t − ½."""
    return _pieces(t, lambda s: s ** 3 - 0.5 * s ** 4, lambda s: s - 0.5)


def smooth_s2(t):
    """∫∫smoothstep: 0; t⁴/4 − t⁵/10; t²/2 − t/2 + 3/20."""
    return _pieces(t, lambda s: 0.25 * s ** 4 - 0.1 * s ** 5,
                   lambda s: 0.5 * s * s - 0.5 * s + 0.15)


def _heckbert_01(x, w, kernel, f1, f2):
    """Heckbert form for f = 0 left of 0 and 1 right of 1, exact outside the support."""
    h = half_width(w, kernel)
    v = box_filter(f1, x, w) if kernel == Filter.BOX else tent_filter(f2, x, w)
    return np.where(x + h <= 0.0, 0.0, np.where(x - h >= 1.0, 1.0, v))


def _gauss_quad_01(x, w, n: int, weight):
    """∫₀¹ weight(t) Φ((x − t)/w) dt by n-point Gauss–Legendre (f̂ of f = ∫weight)."""
    t, c = gauss_legendre01(n)
    c = c * weight(t)
    return sum(ci * ramp_gauss(x - ti, w, 0) for ti, ci in zip(t, c))


# ---- the blurred branch of each primitive (w > 1e-7) ------------------------------------

def abs_blur(x, w, kernel):
    """|t| = 2t₊ − t  ⇒  2R₁(x) − x  (Gaussian: x·erf(x/w√2) + w√(2/π)e^(−x²/2w²))."""
    return 2.0 * RAMPS[kernel](x, w, 1) - x


def sign_blur(x, w, kernel):
    """sign t = 2H(t) − 1  ⇒  2R₀(x) − 1  (Gaussian: erf(x/w√2))."""
    return 2.0 * RAMPS[kernel](x, w, 0) - 1.0


def step0_blur(x, w, kernel):
    """H(t)  ⇒  R₀(x), the kernel's CDF  (Gaussian: ½(1 + erf(x/w√2)))."""
    return RAMPS[kernel](x, w, 0)


def sat_blur(x, w, kernel):
    """clamp(t, 0, 1) = t₊ − (t − 1)₊ = (|t| − |t − 1| + 1)/2  ⇒  R₁(x) − R₁(x − 1)."""
    ramp = RAMPS[kernel]
    narrow = ramp(x, w, 1) - ramp(x - 1.0, w, 1)
    if kernel == Filter.GAUSS:
        wide = _gauss_quad_01(x, w, 5, np.ones_like)
        return np.where(w < 1.0, narrow, wide)
    return np.where(half_width(w, kernel) < 1.0, narrow, _heckbert_01(x, w, kernel, sat_f1, sat_f2))


def smooth_blur(x, w, kernel):
    """s = 3t₊² − 2t₊³ + 3(t−1)₊² + 2(t−1)₊³  ⇒  the same combination of R₂, R₃."""
    ramp = RAMPS[kernel]
    y = np.where(x > 0.5, 1.0 - x, x)  # s(t) = 1 − s(1 − t): keep the ramps small
    v = 3.0 * ramp(y, w, 2) - 2.0 * ramp(y, w, 3) + 3.0 * ramp(y - 1.0, w, 2) + 2.0 * ramp(y - 1.0, w, 3)
    narrow = np.where(x > 0.5, 1.0 - v, v)
    if kernel == Filter.GAUSS:
        wide = _gauss_quad_01(x, w, 5, lambda t: 6.0 * t * (1.0 - t))
        return np.where(w < 1.0, narrow, wide)
    wide = _heckbert_01(x, w, kernel, smooth_s1, smooth_s2)
    return np.where(half_width(w, kernel) < 1.0, narrow, wide)


def fract_near(r, w, kernel):
    """fract̂ = r + P(e > r) + P(e > 1 + r) − P(e > 1 − r), r = x − rint(x) ∈ [−½, ½].

    From floor(t) = n − 2 + H(t − n + 1) + H(t − n) + H(t − n − 1) on [n − 2, n + 2): exact for
    box/tent with half-width ≤ 1.5; for the Gaussian it drops the integers beyond n ± 1, an
    error ≤ 1e-9 for w < 0.25.
    """
    return r + tail(r, w, kernel) + tail(1.0 + r, w, kernel) - tail(1.0 - r, w, kernel)


def fract_series(r, w, terms: int = FRACT_TERMS):
    """Gaussian: ½ − Σₙ e^(−2π²n²w²) sin(2πnr)/(πn), n = 1..terms."""
    s = 0.5
    for n in range(1, terms + 1):
        s = s - np.exp(-2.0 * (math.pi * n * w) ** 2) * np.sin(2.0 * math.pi * n * r) / (math.pi * n)
    return s


def _fract(t):
    return t - np.floor(t)


def fract_wide(r, w, kernel):
    """Heckbert with the linear parts of F₁, F₂ differenced exactly (bounded remainders):
    box ½ + [h(fract(r+a)) − h(fract(r−a))]/4a, h(f) = f(f − 1);
    tent ½ + [g(fract(r+T)) − 2g(fract r) + g(fract(r−T))]/12T², g(f) = f(2f − 1)(f − 1)."""
    h = half_width(w, kernel)
    if kernel == Filter.BOX:
        return 0.5 + (_fract_h(_fract(r + h)) - _fract_h(_fract(r - h))) / (4.0 * h)
    g = _fract_g(_fract(r + h)) - 2.0 * _fract_g(_fract(r)) + _fract_g(_fract(r - h))
    return 0.5 + g / (12.0 * h * h)


def _fract_h(f):
    """2F₁(t) − t = f² − f, f = fract t."""
    return f * (f - 1.0)


def _fract_g(f):
    """12F₂(t) − 3t² + t = 2f³ − 3f² + f, f = fract t."""
    return f * (2.0 * f - 1.0) * (f - 1.0)


def fract_blur(x, w, kernel):
    """fract̂(x), 1-periodic, on r = x − rint(x) ∈ [−½, ½] (exact in floating point, and the
    jump sits at r = 0, so rounding near it does not move the jump).

    Truncation rule (Gaussian), measured in float64 against the Poisson sum over 30 integers on
    each side and the 60-term series (they agree to 1e-15), max over x: the near form (3 erfc)
    has error 3e-14 at w = 0.2, 2.1e-10 at 0.24, 9.9e-10 at 0.25, 4e-9 at 0.26, 2.9e-7 at 0.3;
    the 3-term series has 2.6e-7 at 0.2, 1e-9 at 0.24, 2.1e-10 at 0.25, 3.6e-14 at 0.3 (the
    series is exact to float64 from w = 0.5 on; at w = 0.05 it would need ~25 terms for 1e-4).
    Switching at w = 0.25 bounds the truncation error by 1e-9 for every w; float32 rounding
    (~1e-7) dominates.  Box/tent: the near form is exact for half-width ≤ 1.5 and is used up to
    1; the wide Heckbert form is exact everywhere and well conditioned there.
    """
    r = x - np.rint(x)
    if kernel == Filter.GAUSS:
        return np.where(w < FRACT_SWITCH_W, fract_near(r, w, kernel), fract_series(r, w))
    return np.where(half_width(w, kernel) <= 1.0, fract_near(r, w, kernel), fract_wide(r, w, kernel))


def sinc(u):
    """sin u / u (1 − u²/6 near 0)."""
    safe = np.where(np.abs(u) < 1e-3, 1.0, u)
    return np.where(np.abs(u) < 1e-3, 1.0 - u * u / 6.0, np.sin(safe) / safe)


def sinhc(u):
    """sinh u / u (1 + u²/6 near 0)."""
    safe = np.where(np.abs(u) < 1e-3, 1.0, u)
    return np.where(np.abs(u) < 1e-3, 1.0 + u * u / 6.0, np.sinh(safe) / safe)


def char_fn(w, kernel):
    """k̂(1) = E[cos e]: Gaussian e^(−w²/2), box sinc(a), tent sinc(T/2)²."""
    if kernel == Filter.GAUSS:
        return np.exp(-0.5 * w * w)
    return sinc(SQRT3 * w) if kernel == Filter.BOX else sinc(0.5 * SQRT6 * w) ** 2


def mgf(w, kernel):
    """E[e^e]: Gaussian e^(w²/2), box sinh(a)/a, tent (sinh(T/2)/(T/2))²."""
    if kernel == Filter.GAUSS:
        return np.exp(0.5 * w * w)
    return sinhc(SQRT3 * w) if kernel == Filter.BOX else sinhc(0.5 * SQRT6 * w) ** 2


def sin_blur(x, w, kernel):
    """sin x · k̂(1)."""
    return np.sin(x) * char_fn(w, kernel)


def cos_blur(x, w, kernel):
    """cos x · k̂(1)."""
    return np.cos(x) * char_fn(w, kernel)


def exp_blur(x, w, kernel):
    """e^x · E[e^e]  (Gaussian: exp(x + w²/2))."""
    if kernel == Filter.GAUSS:
        return np.exp(x + 0.5 * w * w)
    return np.exp(x) * mgf(w, kernel)


def even_moment(w, k: int, kernel: str):
    """m_2k = E[e^2k]: Gaussian w^2k (2k−1)!!, box a^2k/(2k+1), tent 2T^2k/((2k+1)(2k+2))."""
    if kernel == Filter.GAUSS:
        return w ** (2 * k) * math.prod(range(1, 2 * k, 2))
    if kernel == Filter.BOX:
        return (SQRT3 * w) ** (2 * k) / (2 * k + 1)
    return 2.0 * (SQRT6 * w) ** (2 * k) / ((2 * k + 1) * (2 * k + 2))


def pown_blur(x, w, kernel, n: int):
    """x^n ⇒ Σ_k C(n, 2k) x^(n−2k) m_2k (odd moments vanish)."""
    return sum(math.comb(n, 2 * k) * x ** (n - 2 * k) * even_moment(w, k, kernel)
               for k in range(n // 2 + 1))


def smoothstep01(t):
    """s(t) = 3t² − 2t³ on [0, 1], clamped outside."""
    c = np.clip(t, 0.0, 1.0)
    return c * c * (3.0 - 2.0 * c)


EXACT: dict[str, Callable] = {
    "abs": np.abs,
    "sign": np.sign,
    "step0": lambda x: np.where(x >= 0.0, 1.0, 0.0),
    "sat": lambda x: np.clip(x, 0.0, 1.0),
    "fract": _fract,
    "sin": np.sin,
    "cos": np.cos,
    "exp": np.exp,
    "pown": lambda x, n: x ** n,
    "smooth": smoothstep01,
}
BLUR: dict[str, Callable] = {
    "abs": abs_blur, "sign": sign_blur, "step0": step0_blur, "sat": sat_blur,
    "fract": fract_blur, "sin": sin_blur, "cos": cos_blur, "exp": exp_blur,
    "pown": pown_blur, "smooth": smooth_blur}
#: Where each bounded/periodic f̂ goes as w → ∞ (None: unbounded f, no mean).
MEANS = {"abs": None, "sign": 0.0, "step0": 0.5, "sat": 0.5, "fract": 0.5, "sin": 0.0,
         "cos": 0.0, "exp": None, "pown": None, "smooth": 0.5}


def evaluate(fn: str, kernel: str, x, w, *extra):
    """f̂(x, w) in float64, broadcast; f(x) exactly where w ≤ 1e-7."""
    x = np.asarray(x, dtype=np.float64)
    w = np.asarray(w, dtype=np.float64)
    x, w = np.broadcast_arrays(x, w)
    tiny = w <= TINY_W
    blurred = BLUR[fn](x, np.where(tiny, 1.0, w), kernel, *extra)
    out: np.ndarray = np.where(tiny, EXACT[fn](x, *extra), blurred)
    return out[()]


def _pown_numpy(kernel):
    def pown(x, w, n):
        n = int(n)
        if n < 0:
            raise ValueError(f"pown needs an integer n >= 0, not {n}")
        return evaluate("pown", kernel, x, w, n)
    return pown


_NOTES = {
    "fract": "Gaussian: 3-tail Poisson form below w = 0.25, 3-term series above (error < 1e-9)",
    "exp": "relative tolerance",
    "pown": "integer n >= 0 (tested 0..8); relative tolerance",
    "sat": "exact: (abs(x) - abs(x-1) + 1)/2",
}


def _make(fn: str, kernel: str) -> Primitive:
    name = primitive_name(fn, kernel)
    numpy = _pown_numpy(kernel) if fn == "pown" else functools.partial(evaluate, fn, kernel)
    return Primitive(name=name, fn=fn, kernel=kernel, numpy=numpy,
                     extra_int_arg=fn == "pown", note=_NOTES.get(fn, ""),
                     relative=fn in ("exp", "pown"))


PRIMITIVES: dict[str, Primitive] = {primitive_name(fn, k): _make(fn, k) for fn in FNS
                                    for k in KERNELS}
BL_PRIMITIVES.update(PRIMITIVES)  # what the IR evaluator computes a BLCall of them with


def primitive(fn: str, kernel: str) -> Primitive:
    """The registered primitive for ``fn`` under ``kernel``; ValueError lists the known ones."""
    try:
        return PRIMITIVES[primitive_name(fn, kernel)]
    except KeyError:
        raise ValueError(f"no band-limited primitive {fn!r} for kernel {kernel!r}; "
                         f"functions: {', '.join(FNS)}; kernels: {', '.join(KERNELS)}") from None
