"""Univariate piecewise polynomials: the exact form of a subprogram f(g) of one scalar g that is
built from polynomials, steps, abs, clamps, min/max with constants and the periodic fract/floor
(docs/piecewise.md).

A :class:`Uni` is f = A + P with A *aperiodic* (finitely many breakpoints, polynomial tails)
and P *periodic* of period T with zero mean (or absent).  floor(g) = g − fract(g) is the
linear trend g plus the periodic −fract(g) + ½, so the class holds staircases too.

Every part is a :class:`Pieces`: breakpoints and one polynomial per piece, right-continuous
(piece k covers [b_k, b_{k+1})), each polynomial in the *local* coordinate t = x − (piece
origin), which keeps coefficients small however far from 0 the piece is: the origin of piece
k ≥ 1 is b_k, of the aperiodic piece 0 its right end b_1 (0 without breakpoints); periodic
parts start with b_0 = 0.

Everything is float64 at compile time and normalized after every operation (adjacent equal
pieces merged, the periodic mean moved into A, the shortest period found, coefficients rounded
to 13 significant digits), so equivalent spellings of a pattern reach the same value, which
emits the same code.  An operation that leaves the class (a product of a ramp and a periodic
function, fract of a parabola, more than MAX_PIECES pieces...) raises :class:`Unsupported`;
the recognizer then treats the node as opaque.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Sequence

import numpy as np
from numpy.polynomial import polynomial as npoly

from clbl.bandlimit.poly import (  # noqa: F401 -- the algebra's names, for its users
    MAX_DEGREE, Poly, Unsupported, _round, clean, degree, padd, pcompose, pequal, peval,
    pintegral, pmul, prange, pscale, pshift, psub, roots_in)

MAX_PIECES = 64  # per period, or in all for an aperiodic part
MAX_PERIOD_RATIO = 64  # common periods n1·T1 = n2·T2 with n ≤ this
SNAP = 1e-9  # values this close (relative to max(1, |b|)) to a breakpoint b are on it
INF = math.inf


# ---- pieces --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Seg:
    """One piece: [lo, hi) with its polynomial in t = x − origin."""

    lo: float
    hi: float
    origin: float
    poly: Poly

    def at(self, origin: float) -> Poly:
        """The polynomial in t = x − ``origin``."""
        return self.poly if origin == self.origin else pshift(self.poly, origin - self.origin)


@dataclass(frozen=True)
class Pieces:
    """Breakpoints and local polynomials; ``period`` None: aperiodic on the whole line
    (len(polys) = len(breaks) + 1), else on [0, period) with breaks[0] = 0."""

    breaks: tuple[float, ...]
    polys: tuple[Poly, ...]
    period: float | None = None

    def segs(self) -> list[Seg]:
        b = self.breaks
        if self.period is None:
            edges = (-INF,) + b + (INF,)
            origins = [b[0] if b else 0.0] + list(b)
        else:
            edges = b + (self.period,)
            origins = list(b)
        return [Seg(edges[k], edges[k + 1], origins[k], p) for k, p in enumerate(self.polys)]

    @property
    def degree(self) -> int:
        return max(degree(p) for p in self.polys)

    def is_const(self) -> bool:
        return len(self.polys) == 1 and degree(self.polys[0]) == 0

    def __call__(self, x):
        """Exact values (numpy, float64), right-continuous."""
        x = np.asarray(x, np.float64)
        if self.period is not None:
            x = x - self.period * np.floor(x / self.period)
        idx = np.searchsorted(np.asarray(self.breaks), x, side="right")
        if self.period is None:
            origins = np.asarray([self.breaks[0] if self.breaks else 0.0] + list(self.breaks))
        else:
            idx = idx - 1
            origins = np.asarray(self.breaks)
        out = np.zeros_like(x)
        for k, p in enumerate(self.polys):
            sel = idx == k
            out = np.where(sel, npoly.polyval(x - origins[k], p), out)
        return out


def _period(p: Pieces) -> float:
    """The period of a part known to be periodic."""
    if p.period is None:
        raise TypeError("an aperiodic part where a periodic one is needed")
    return p.period


def from_segs(segs: list[Seg], period: float | None) -> Pieces:
    """Pieces from consecutive segments, adjacent equal polynomials merged."""
    merged: list[Seg] = []
    for s in segs:
        if s.hi <= s.lo:
            continue
        if merged and pequal(merged[-1].at(s.origin), s.poly):
            m = merged[-1]
            merged[-1] = Seg(m.lo, s.hi, m.origin, m.poly)
        else:
            merged.append(s)
    if len(merged) > MAX_PIECES:
        raise Unsupported(f"more than {MAX_PIECES} pieces")
    if period is not None:  # a break rounded onto the period's end is no break
        while len(merged) > 1 and _round(merged[-1].lo) >= period:
            merged.pop()
    if period is None:
        breaks = tuple(_round(s.lo) for s in merged[1:])
        origins: Sequence[float] = [breaks[0] if breaks else 0.0] + list(breaks)
    else:
        breaks = origins = tuple(_round(s.lo) for s in merged)
    polys = tuple(s.at(o) for s, o in zip(merged, origins))
    return Pieces(breaks, polys, period)


def const_pieces(c: float) -> Pieces:
    return Pieces((), (clean([c]),))


def refine(a: Pieces, cuts: list[float]) -> list[Seg]:
    """a's segments split at ``cuts`` (inside them)."""
    out = []
    for s in a.segs():
        inner = sorted(c for c in cuts if s.lo < c < s.hi)
        edges = [s.lo] + inner + [s.hi]
        out += [Seg(lo, hi, s.origin, s.poly) for lo, hi in zip(edges[:-1], edges[1:])]
    return out


def _origin(lo: float, hi: float) -> float:
    """The local origin of a piece [lo, hi): its left end, else its right end, else 0."""
    return lo if math.isfinite(lo) else hi if math.isfinite(hi) else 0.0


def combine(a: Pieces, b: Pieces, op: Callable[[Poly, Poly], Poly]) -> Pieces:
    """Pointwise op of two parts of the same kind (same period)."""
    cuts_b = list(b.breaks) if b.period is None else list(b.breaks[1:])
    segs_b = b.segs()
    starts = [g.lo for g in segs_b]
    segs = []
    for sa in refine(a, cuts_b):
        sb = segs_b[max(bisect.bisect_right(starts, sa.lo) - 1, 0)]  # the piece at sa.lo
        origin = _origin(sa.lo, sa.hi)
        segs.append(Seg(sa.lo, sa.hi, origin, op(sa.at(origin), sb.at(origin))))
    return from_segs(segs, a.period)


def repeat(p: Pieces, n: int) -> Pieces:
    """A periodic part written over n of its periods (period n·T)."""
    if n == 1:
        return p
    t = _period(p)
    segs = [Seg(s.lo + k * t, s.hi + k * t, s.origin + k * t, s.poly)
            for k in range(n) for s in p.segs()]
    out = Pieces(tuple(s.lo for s in segs), tuple(s.poly for s in segs), n * t)
    if len(out.polys) > MAX_PIECES:
        raise Unsupported(f"more than {MAX_PIECES} pieces")
    return out


def common_period(t1: float, t2: float) -> tuple[int, int]:
    """The smallest n1, n2 with n1·t1 = n2·t2 (relative 1e-9), n ≤ MAX_PERIOD_RATIO."""
    ratio = Fraction(t2 / t1).limit_denominator(MAX_PERIOD_RATIO)
    n1, n2 = ratio.numerator, ratio.denominator
    if n1 == 0 or n1 > MAX_PERIOD_RATIO or abs(n1 * t1 - n2 * t2) > 1e-9 * n1 * t1:
        raise Unsupported(f"incommensurate periods {t1} and {t2}")
    return n1, n2


def shape(p: Pieces) -> tuple[float, Pieces]:
    """(k, q) with p = k·q and q's coefficient of largest magnitude 1 (the first of them);
    (1, p) for a zero p: the parts of one shape share their blur (a checker's factors ½ ± P)."""
    k = max((c for poly in p.polys for c in poly), key=abs, default=0.0)
    if k == 0.0 or k == 1.0:
        return 1.0, p
    return k, Pieces(p.breaks, tuple(tuple(c / k for c in poly) for poly in p.polys), p.period)


def mean(p: Pieces) -> float:
    return sum(pintegral(s.poly, s.lo - s.origin, s.hi - s.origin) for s in p.segs()) / _period(p)


def rotate(p: Pieces, shift: float) -> Pieces:
    """The periodic part x ↦ p(x + shift)."""
    t = _period(p)
    shift = shift - t * math.floor(shift / t)
    segs = []
    for s in p.segs():
        for k in (0, 1):  # a piece moved left by shift, wrapped once into [0, t)
            lo, hi = s.lo - shift + k * t, s.hi - shift + k * t
            lo, hi = max(lo, 0.0), min(hi, t)
            if hi > lo:
                segs.append(Seg(lo, hi, s.origin - shift + k * t, s.poly))
    segs.sort(key=lambda g: g.lo)
    return from_segs([Seg(g.lo, g.hi, g.lo, g.at(g.lo)) for g in segs], t)


def restrict(p: Pieces, period: float) -> Pieces:
    """p, known to repeat every ``period``, written over its first ``period``."""
    segs = [Seg(g.lo, min(g.hi, period), g.origin, g.poly) for g in refine(p, [period])
            if g.lo < period]
    return from_segs(segs, _round(period))


def _genuine_breaks(p: Pieces) -> list[float]:
    """The breakpoints where a periodic part changes polynomial (0 only if it does there)."""
    segs = p.segs()
    at_zero = len(segs) > 1 or not pequal(segs[-1].at(_period(p)), segs[0].poly)
    return ([0.0] if at_zero else []) + list(p.breaks[1:])


def _shift_invariant(points: list[float], shift: float, period: float) -> bool:
    tol = 1e-9 * period
    for b in points:
        c = (b + shift) % period
        if not any(min(abs(c - q), period - abs(c - q)) <= tol for q in points):
            return False
    return True


def shortest_period(p: Pieces) -> Pieces:
    """p over its shortest period T/k (k ≤ 16): the genuine breakpoints must repeat every T/k
    (a cheap test) before the pieces are compared."""
    breaks = _genuine_breaks(p)
    t = _period(p)
    for k in range(16, 1, -1):
        if len(breaks) % k or not _shift_invariant(breaks, t / k, t):
            continue
        diff = combine(p, rotate(p, t / k), psub)
        if all(pequal(q, (0.0,)) for q in diff.polys):
            return restrict(p, t / k)
    return p


# ---- f = A + P --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Uni:
    """f = aper + per (per: periodic, zero mean, or None)."""

    aper: Pieces
    per: Pieces | None = None

    def __call__(self, x):
        x = np.asarray(x, np.float64)
        return self.aper(x) + (self.per(x) if self.per is not None else 0.0)

    @property
    def trivial(self) -> bool:
        """Linear: band-limiting changes nothing."""
        return self.per is None and not self.aper.breaks and self.aper.degree <= 1

    def const_value(self) -> float | None:
        return self.aper.polys[0][0] if self.per is None and self.aper.is_const() else None

    @property
    def discrete(self) -> bool:
        """Piecewise constant with finitely many values: aperiodic with no ramps, or periodic
        part and a constant (a staircase such as floor is not)."""
        parts = [self.aper] + ([self.per] if self.per is not None else [])
        return all(p.degree == 0 for p in parts) and (self.per is None or self.aper.is_const())


def normalize(aper: Pieces, per: Pieces | None) -> Uni:
    """The periodic part over its shortest period with zero mean (its mean moved into A)."""
    if per is not None:
        per = shortest_period(per)
        m = mean(per)
        if abs(m) > 1e-13:
            per = combine(per, Pieces((0.0,), ((m,),), per.period), psub)
            aper = combine(aper, const_pieces(m), padd)
        if all(pequal(q, (0.0,)) for q in per.polys):
            per = None
    return Uni(aper, per)


def constant(c: float) -> Uni:
    return Uni(const_pieces(c))


VARIABLE = Uni(Pieces((), ((0.0, 1.0),)))


def _per_add(a: Pieces | None, b: Pieces | None) -> Pieces | None:
    if a is None or b is None:
        return b if a is None else a
    n1, n2 = common_period(_period(a), _period(b))
    return combine(repeat(a, n1), repeat(b, n2), padd)


def _per_scaled(p: Pieces | None, k: float) -> Pieces | None:
    return None if p is None else Pieces(p.breaks, tuple(pscale(q, k) for q in p.polys), p.period)


def add(f: Uni, g: Uni) -> Uni:
    return normalize(combine(f.aper, g.aper, padd), _per_add(f.per, g.per))


def scale(f: Uni, k: float) -> Uni:
    aper = Pieces(f.aper.breaks, tuple(pscale(q, k) for q in f.aper.polys))
    return normalize(aper, _per_scaled(f.per, k))


def mul(f: Uni, g: Uni) -> Uni:
    """f·g where it stays in the class: A·A, P·P, and A·P with a constant A."""
    if (f.per is not None and not g.aper.is_const()) or (g.per is not None and not f.aper.is_const()):
        raise Unsupported("product of an aperiodic ramp or step and a periodic function")
    aper = combine(f.aper, g.aper, pmul)
    per = None
    if f.per is not None:
        per = _per_scaled(f.per, g.aper.polys[0][0])
    if g.per is not None:
        per = _per_add(per, _per_scaled(g.per, f.aper.polys[0][0]))
    if f.per is not None and g.per is not None:
        n1, n2 = common_period(_period(f.per), _period(g.per))
        per = _per_add(per, combine(repeat(f.per, n1), repeat(g.per, n2), pmul))
    return normalize(aper, per)


# ---- composition with an outer piecewise function ----------------------------------------------

@dataclass(frozen=True)
class Outer:
    """An outer function φ(y): its pieces (aperiodic, or periodic of ``pieces.period``) for
    non-constant inner pieces, and ``point`` for the exact value at a constant (a constant
    inner piece may sit exactly on a breakpoint: step(1, mod(floor(s), 2)))."""

    name: str
    pieces: Pieces
    point: Callable[[float], float]


def snap(v: float, points) -> float:
    """v moved onto the nearest of ``points`` within SNAP (float noise of compile-time math)."""
    for b in points:
        if abs(v - b) <= SNAP * max(1.0, abs(b)):
            return b
    return v


def _outer_breaks(phi: Outer, lo: float, hi: float) -> list[float]:
    """φ's breakpoints within [lo, hi] (all of them for aperiodic φ)."""
    p = phi.pieces
    if p.period is None:
        return list(p.breaks)
    k0, k1 = math.floor(lo / p.period) - 1, math.ceil(hi / p.period) + 1
    if k1 - k0 > 4 * MAX_PIECES:
        raise Unsupported("too many crossings")
    return [b + k * p.period for k in range(k0, k1 + 1) for b in p.breaks]


def _outer_at(phi: Outer, y: float) -> tuple[float, Poly]:
    """(origin, polynomial in y − origin) of φ's piece containing y."""
    p = phi.pieces
    shift = 0.0 if p.period is None else p.period * math.floor(y / p.period)
    seg = next(s for s in p.segs() if s.lo <= y - shift < s.hi)
    return seg.origin + shift, seg.poly


def _inside(a: float, b: float) -> float:
    """A point inside the local interval (a, b), which may be infinite."""
    if math.isfinite(a) and math.isfinite(b):
        return (a + b) / 2
    if math.isfinite(b):
        return b - 1.0 - abs(b)
    return a + 1.0 + abs(a) if math.isfinite(a) else 0.0


def _compose_seg(s: Seg, phi: Outer) -> list[Seg]:
    """φ on one inner piece: split where it crosses φ's breakpoints, compose the polynomials."""
    inner = s.poly
    tlo, thi = s.lo - s.origin, s.hi - s.origin
    if degree(inner) == 0:
        value = snap(inner[0], _outer_breaks(phi, inner[0], inner[0]))
        return [Seg(s.lo, s.hi, s.origin, clean([phi.point(value)]))]
    if phi.pieces.period is None:
        levels = _outer_breaks(phi, -INF, INF)
    else:
        ylo, yhi = prange(inner, tlo, thi)
        levels = [b for b in _outer_breaks(phi, ylo, yhi) if ylo <= b <= yhi]
    cuts = sorted({r for b in levels for r in roots_in(padd(inner, (-b,)), tlo, thi)})
    if len(cuts) > 4 * MAX_PIECES:
        raise Unsupported("too many crossings")
    edges = [tlo] + cuts + [thi]
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        origin_y, outer = _outer_at(phi, float(peval(inner, _inside(a, b))))
        origin = s.origin + _origin(a, b)
        local = padd(pshift(inner, origin - s.origin), (-origin_y,))
        out.append(Seg(s.origin + a, s.origin + b, origin, pcompose(outer, local)))
    return out


def _trend_period(slope: float, per: Pieces | None, outer_period: float) -> float:
    """The period of φ(a·x + P(x)) for φ of ``outer_period``: n·T_P with a·n·T_P/Q integral."""
    if per is None:
        return outer_period / abs(slope)
    t = _period(per)
    for n in range(1, MAX_PERIOD_RATIO + 1):
        k = slope * n * t / outer_period
        if round(k) != 0 and abs(k - round(k)) <= 1e-9 * max(1.0, abs(k)):
            return n * t
    raise Unsupported("trend and period incommensurate")


def _bounded_crossings(phi: Outer, f: Uni) -> Uni:
    """φ(a·x + b + P(x)) for an aperiodic φ with constant outer pieces (a step, a clamp, sign
    of a staircase such as floor(x)): f crosses φ's breakpoints only over a bounded range of x,
    whole periods of which are composed piece by piece; beyond it φ sits on a tail."""
    per = f.per
    if per is None:
        raise TypeError("no periodic part")
    lin, t = f.aper.polys[0], _period(per)
    a, b = lin[1], lin[0]
    lows, highs = zip(*(prange(g.poly, g.lo - g.origin, g.hi - g.origin) for g in per.segs()))
    lo_y, hi_y = phi.pieces.breaks[0], phi.pieces.breaks[-1]
    ends = sorted([(lo_y - b - max(highs)) / a, (hi_y - b - min(lows)) / a])
    if not all(map(math.isfinite, ends)):  # a breakpoint past float's range (clamp to 1e39)
        raise Unsupported("a breakpoint at infinity")
    n0, n1 = math.floor(ends[0] / t) - 1, math.ceil(ends[1] / t) + 1
    if (n1 - n0) * len(per.polys) > 4 * MAX_PIECES:
        raise Unsupported("too many crossings")
    base = [Seg(g.lo + k * t, g.hi + k * t, g.origin + k * t,
                padd(g.poly, pshift(lin, g.origin + k * t))) for k in range(n0, n1)
            for g in per.segs()]
    left, right = phi.pieces.polys[0], phi.pieces.polys[-1]
    tails = (left, right) if a > 0 else (right, left)
    segs = [Seg(-INF, n0 * t, n0 * t, tails[0])]
    segs += [x for g in base for x in _compose_seg(g, phi)]
    segs.append(Seg(n1 * t, INF, n1 * t, tails[1]))
    return normalize(from_segs(segs, None), None)


def compose(phi: Outer, f: Uni) -> Uni:
    """φ(f(x)) as a Uni, or Unsupported."""
    outer_period = phi.pieces.period
    ramp = not f.aper.breaks and f.aper.degree == 1
    if outer_period is not None and ramp:  # fract(a·x + b + P(x)): periodic
        period = _trend_period(f.aper.polys[0][1], f.per, outer_period)
        lin = f.aper.polys[0]
        if f.per is None:
            base = [Seg(0.0, period, 0.0, lin)]
        else:
            base = [Seg(g.lo, g.hi, g.origin, padd(g.poly, pshift(lin, g.origin)))
                    for g in repeat(f.per, round(period / _period(f.per))).segs()]
        segs = [x for g in base for x in _compose_seg(g, phi)]
        return normalize(const_pieces(0.0), from_segs(segs, _round(period)))
    if f.per is None:  # aperiodic: finitely many roots (a periodic φ needs bounded tails)
        segs = [x for g in f.aper.segs() for x in _compose_seg(g, phi)]
        return normalize(from_segs(segs, None), None)
    if f.aper.is_const():
        c = f.aper.polys[0][0]
        base = [Seg(g.lo, g.hi, g.origin, padd(g.poly, (c,))) for g in f.per.segs()]
        segs = [x for g in base for x in _compose_seg(g, phi)]
        return normalize(const_pieces(0.0), from_segs(segs, f.per.period))
    if ramp and phi.pieces.breaks and all(degree(q) == 0 for q in (phi.pieces.polys[0],
                                                                    phi.pieces.polys[-1])):
        return _bounded_crossings(phi, f)
    raise Unsupported(f"{phi.name} of a sum of an aperiodic and a periodic function")
