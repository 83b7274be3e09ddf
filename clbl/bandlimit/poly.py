"""Polynomials as tuples of float64 coefficients, lowest degree first: the arithmetic,
shifts, composition, integrals, real roots and ranges that the piecewise algebra
(clbl.bandlimit.piecewise, docs/piecewise.md) is built on.  Coefficients are rounded to 13
significant digits after every operation, so equal polynomials compare equal.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import polynomial as npoly

Poly = tuple[float, ...]
MAX_DEGREE = 8


class Unsupported(Exception):
    """The operation's result is not a univariate piecewise polynomial of this class."""


# ---- polynomials (tuples of coefficients, lowest first) -------------------------------------

def _round(c: float) -> float:
    """c to 13 significant digits."""
    if c == 0.0 or not math.isfinite(c):
        return 0.0 if c == 0.0 else c
    return round(c, 12 - math.floor(math.log10(abs(c))))


def clean(c) -> Poly:
    """Coefficients rounded to 13 significant digits, negligible ones dropped, trailing zeros
    trimmed: tiny float noise must not make two spellings of one function differ."""
    c = [float(x) for x in c]
    scale = max((abs(x) for x in c), default=0.0)
    out = [_round(x) if abs(x) > 1e-12 * max(scale, 1.0) else 0.0 for x in c]
    while len(out) > 1 and out[-1] == 0.0:
        out.pop()
    if any(not math.isfinite(x) for x in out):
        raise Unsupported("non-finite coefficient")
    return tuple(out) or (0.0,)


def degree(p: Poly) -> int:
    return len(p) - 1


def padd(a: Poly, b: Poly) -> Poly:
    return clean(npoly.polyadd(a, b))


def pmul(a: Poly, b: Poly) -> Poly:
    out = clean(npoly.polymul(a, b))
    if degree(out) > MAX_DEGREE:
        raise Unsupported(f"degree {degree(out)} > {MAX_DEGREE}")
    return out


def pscale(a: Poly, k: float) -> Poly:
    return clean([k * x for x in a])


_BINOMIAL = [[math.comb(j, k) for k in range(MAX_DEGREE + 2)] for j in range(MAX_DEGREE + 2)]


def pshift(p: Poly, s: float) -> Poly:
    """q(t) = p(t + s): q_k = Σ_{j ≥ k} p_j C(j, k) s^(j − k)."""
    if s == 0.0:
        return p
    n = len(p)
    powers = [1.0] * n
    for i in range(1, n):
        powers[i] = powers[i - 1] * s
    return clean([sum(p[j] * _BINOMIAL[j][k] * powers[j - k] for j in range(k, n))
                  for k in range(n)])


def pcompose(outer: Poly, inner: Poly) -> Poly:
    """outer(inner(t))."""
    out: np.ndarray = np.zeros(1)
    for c in reversed(outer):
        out = npoly.polyadd(npoly.polymul(out, inner), (c,))
        if len(out) - 1 > MAX_DEGREE:
            raise Unsupported(f"degree > {MAX_DEGREE}")
    return clean(out)


def peval(p: Poly, t):
    return npoly.polyval(t, p)


def pequal(a: Poly, b: Poly) -> bool:
    n = max(len(a), len(b))
    pa, pb = list(a) + [0.0] * (n - len(a)), list(b) + [0.0] * (n - len(b))
    scale = max(1.0, *map(abs, pa), *map(abs, pb))
    return all(abs(x - y) <= 1e-11 * scale for x, y in zip(pa, pb))


def pintegral(p: Poly, lo: float, hi: float) -> float:
    q = npoly.polyint(p)
    return float(npoly.polyval(hi, q) - npoly.polyval(lo, q))


def roots_in(p: Poly, lo: float, hi: float) -> list[float]:
    """Real roots of p strictly inside (lo, hi), sorted (polished by Newton steps)."""
    if degree(p) < 1:
        return []
    if degree(p) == 1:
        cand = [-p[0] / p[1]]
    else:
        cand = [r.real for r in npoly.polyroots(p) if abs(r.imag) <= 1e-7 * max(1.0, abs(r))]
    d = npoly.polyder(p)
    out: list[float] = []
    for r in cand:
        for _ in range(3):
            slope = npoly.polyval(r, d)
            if slope == 0:
                break
            r -= npoly.polyval(r, p) / slope
        if lo < r < hi and not any(abs(r - o) <= 1e-12 * max(1.0, abs(r)) for o in out):
            out.append(float(r))
    return sorted(out)


def prange(p: Poly, lo: float, hi: float) -> tuple[float, float]:
    """min and max of p over [lo, hi] (infinite ends only for constant p)."""
    if degree(p) < 1:
        return p[0], p[0]
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise Unsupported("unbounded range")
    pts = [lo, hi] + roots_in(clean(npoly.polyder(p)), lo, hi)
    vals = [float(npoly.polyval(t, p)) for t in pts]
    return min(vals), max(vals)


def psub(a: Poly, b: Poly) -> Poly:
    return padd(a, pscale(b, -1.0))
