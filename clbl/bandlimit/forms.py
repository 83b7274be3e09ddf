"""Recognition of piecewise-polynomial subprograms in the canonical IR (docs/piecewise.md).

Every float scalar node gets a :class:`Form`: a sum of products of univariate piecewise
polynomials (:class:`clbl.bandlimit.piecewise.Uni`) of *atoms*, the subexpressions the
algebra cannot see into (``uv.s``, ``sin(x)``, ``pnoise(p)``...).  Constants, + − × (÷ by a
constant), comparisons and selects, abs, sign, floor, ceil, fract, mod, min, max, clamp,
saturate, smoothstep with constant edges and mix are rules of the algebra; anything else is an
atom.  A non-linear function of a form over several atoms is expanded over the joint values of
its *discrete* atoms (piecewise constant with finitely many values, after reducing modulo the
function's period: the parity of floor(s) + floor(t)), at most one atom staying continuous:
φ(X) = Σ over value combinations of φ(X at those values) · Π indicators, so checkers and
exclusive-ors of stripes become separable sums of products.

A *maximal* node (its form is not linear, and it is the output or has a parent the algebra
does not absorb) is wrapped in :class:`clbl.ir.nodes.Piecewise`: a candidate of its own whose
band-limited form is the exact blur of each factor (:mod:`clbl.bandlimit.pwblur`), exact for
the separable kernel where the atoms are independent axes.  The nodes inside stay candidates
too, so a search can still choose them one by one.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from clbl.bandlimit import piecewise as pw

MAX_TERMS = 32
MAX_STATES = 16  # values of one discrete atom
MAX_COMBOS = 64
Factors = tuple[tuple[int, pw.Uni], ...]


@dataclass(frozen=True)
class Form:
    """Σ coef · Π U(atom): ``terms`` are (coef, factors) with factors sorted by atom index,
    in a normal order (single-atom terms merged into one Uni per atom, constants into one)."""

    terms: tuple[tuple[float, Factors], ...]

    @property
    def atoms(self) -> tuple[int, ...]:
        return tuple(sorted({a for _, fs in self.terms for a, _ in fs}))

    def const_value(self) -> float | None:
        if not self.terms:
            return 0.0
        if len(self.terms) == 1 and not self.terms[0][1]:
            return self.terms[0][0]
        return None

    def uni(self) -> tuple[int, pw.Uni] | None:
        """(atom, f) where the form is f(atom) (constants folded in), else None."""
        atoms = self.atoms
        if len(atoms) != 1 or any(len(fs) > 1 for _, fs in self.terms):
            return None
        total = pw.constant(0.0)
        for c, fs in self.terms:
            total = pw.add(total, pw.scale(fs[0][1], c) if fs else pw.constant(c))
        return atoms[0], total

    @property
    def trivial(self) -> bool:
        """Linear in each atom: band-limiting changes nothing."""
        return all(u.trivial for _, fs in self.terms for _, u in fs)


def make_form(terms) -> Form:
    """The normal form of a list of (coef, factors) terms."""
    const = 0.0
    singles: dict[int, pw.Uni] = {}
    multi: dict[Factors, float] = {}
    for c, fs in terms:
        kept = []
        for atom, u in fs:
            v = u.const_value()
            if v is None:
                kept.append((atom, u))
            else:
                c *= v
        if c == 0.0:
            continue
        if not kept:
            const += c
        elif len(kept) == 1:
            atom, u = kept[0]
            u = pw.scale(u, c)
            singles[atom] = u if atom not in singles else pw.add(singles[atom], u)
        else:
            key = tuple(sorted(kept, key=lambda x: x[0]))
            multi[key] = multi.get(key, 0.0) + c
    multi = _factor(multi)
    for fs in [fs for fs in multi if len(fs) == 1]:  # a product that lost its other factors
        atom, u = fs[0]
        u = pw.scale(u, multi.pop(fs))
        singles[atom] = u if atom not in singles else pw.add(singles[atom], u)
    out: list[tuple[float, Factors]] = []
    if len(singles) == 1 and not multi:  # one atom: constants belong to its function
        (atom, u), = singles.items()
        u = pw.add(u, pw.constant(const))
        v = u.const_value()
        return Form(((v, ()),)) if v is not None else Form(((1.0, ((atom, u),)),))
    if const != 0.0:
        out.append((pw._round(const), ()))
    out += [(1.0, ((a, u),)) for a, u in sorted(singles.items()) if u.const_value() != 0.0]
    out += sorted(((pw._round(c), fs) for fs, c in multi.items() if c != 0.0),
                  key=lambda t: (tuple(a for a, _ in t[1]), repr(t[1])))
    if len(out) > MAX_TERMS:
        raise pw.Unsupported(f"more than {MAX_TERMS} terms")
    return Form(tuple(out))


def _factor(multi: dict) -> dict:
    """Products that differ in one factor merged: c1·U1(a)·V(b) + c2·U2(a)·V(b) is
    (c1·U1 + c2·U2)(a)·V(b), so nested selects and exclusive-ors stay a few products."""
    changed = True
    while changed and len(multi) > 1:
        changed = False
        for atom in sorted({a for fs in multi for a, _ in fs}):
            groups: dict = {}
            for fs in multi:
                if any(a == atom for a, _ in fs):
                    groups.setdefault(tuple(x for x in fs if x[0] != atom), []).append(fs)
            for rest, members in groups.items():
                if len(members) < 2:
                    continue
                total = pw.constant(0.0)
                for fs in members:
                    u = next(u for a, u in fs if a == atom)
                    total = pw.add(total, pw.scale(u, multi.pop(fs)))
                v = total.const_value()
                if v is None:
                    key = tuple(sorted(rest + ((atom, total),), key=lambda x: x[0]))
                    multi[key] = multi.get(key, 0.0) + 1.0
                elif v != 0.0 and rest:
                    multi[rest] = multi.get(rest, 0.0) + v
                changed = True
            if changed:
                break
    return multi


def is_discrete(f: "Form") -> bool:
    return all(u.discrete for _, fs in f.terms for _, u in fs)


def constant(c: float) -> Form:
    return make_form([(c, ())])


def add(f: Form, g: Form) -> Form:
    return make_form(f.terms + g.terms)


def scale(f: Form, k: float) -> Form:
    return make_form([(c * k, fs) for c, fs in f.terms])


def sub(f: Form, g: Form) -> Form:
    return add(f, scale(g, -1.0))


def mul(f: Form, g: Form) -> Form:
    if len(f.terms) * len(g.terms) > 4 * MAX_TERMS:
        raise pw.Unsupported("too many terms")
    out = []
    for (c1, f1), (c2, f2) in itertools.product(f.terms, g.terms):
        factors = dict(f1)
        for atom, u in f2:
            factors[atom] = pw.mul(factors[atom], u) if atom in factors else u
        out.append((c1 * c2, tuple(sorted(factors.items(), key=lambda x: x[0]))))
    return make_form(out)


# ---- outer functions ----------------------------------------------------------------------------

def _outer(name, breaks, polys, point, period=None) -> pw.Outer:
    return pw.Outer(name, pw.Pieces(tuple(breaks), tuple(polys), period), point)


STEP_GE = _outer("step", [0.0], [(0.0,), (1.0,)], lambda v: 1.0 if v >= 0 else 0.0)
STEP_GT = _outer("step", [0.0], [(0.0,), (1.0,)], lambda v: 1.0 if v > 0 else 0.0)
IS_ZERO = _outer("==", [], [(0.0,)], lambda v: 1.0 if v == 0 else 0.0)
ABS = _outer("abs", [0.0], [(0.0, -1.0), (0.0, 1.0)], abs)
SIGN = _outer("sign", [0.0], [(-1.0,), (1.0,)], lambda v: float((v > 0) - (v < 0)))
RAMP = _outer("max", [0.0], [(0.0,), (0.0, 1.0)], lambda v: max(v, 0.0))
FRACT = _outer("fract", [0.0], [(0.0, 1.0)], lambda v: v - math.floor(v), period=1.0)


def clamp_outer(lo: float, hi: float) -> pw.Outer:
    return _outer("clamp", [lo, hi], [(lo,), (lo, 1.0), (hi,)], lambda v: min(max(v, lo), hi))


def of_atom(atom: int, g: pw.Uni) -> Form:
    """The form g(atom)."""
    return make_form([(1.0, ((atom, g),))])


def apply(phi: pw.Outer, x: Form) -> Form:
    """φ(x): exact on constants, composed on one atom, expanded over discrete atoms else."""
    v = x.const_value()
    if v is not None:
        return constant(phi.point(pw.snap(v, pw._outer_breaks(phi, v, v))))
    one = x.uni()
    if one is not None:
        atom, u = one
        return of_atom(atom, pw.compose(phi, u))
    return lattice(phi, x)


def floor(x: Form) -> Form:
    return sub(x, apply(FRACT, x))


def mod(x: Form, c: float) -> Form:
    """mod(x, c) = x − c·floor(x / c) = c·fract(x / c), the latter with nothing to cancel
    (x − c·(x/c) leaves a slope of 1e-13 when c is a float32 constant such as 1/3)."""
    return scale(apply(FRACT, scale(x, 1.0 / c)), c)


# ---- discrete atoms ------------------------------------------------------------------------------

def _reduced(phi: pw.Outer, x: Form) -> Form:
    """For a φ of period Q and an additive x = c + Σ U_v, each U_v taken modulo Q (φ(x) is
    unchanged, and a staircase such as floor(s) becomes finitely many values)."""
    q = phi.pieces.period
    if q is None or any(len(fs) > 1 for _, fs in x.terms):
        return x
    wrap = pw.Outer("mod", pw.Pieces((0.0,), ((0.0, 1.0),), q), lambda v: v - q * math.floor(v / q))
    return make_form([(c, ()) if not fs else (1.0, ((fs[0][0], pw.compose(wrap, pw.scale(fs[0][1], c))),))
                      for c, fs in x.terms])


def _parts(u: pw.Uni) -> pw.Pieces:
    """A discrete Uni as one Pieces: aperiodic, or periodic with the constant added."""
    if u.per is None:
        return u.aper
    c = u.aper.polys[0][0]
    return pw.Pieces(u.per.breaks, tuple(pw.padd(p, (c,)) for p in u.per.polys), u.per.period)


def states(unis: list[pw.Uni]) -> tuple[list[tuple[float, ...]], list[pw.Uni]]:
    """The joint values of discrete functions of one atom and the indicator of each."""
    parts = [_parts(u) for u in unis]
    periods = [p.period for p in parts if p.period is not None]
    if periods and any(p.period is None and not p.is_const() for p in parts):
        raise pw.Unsupported("an aperiodic and a periodic step of one atom")
    period: float | None = None
    if periods:
        common = periods[0]
        for t in periods[1:]:
            common = pw.common_period(common, t)[0] * common
        parts = [pw.repeat(p, round(common / p.period)) if p.period is not None else
                 pw.Pieces((0.0,), p.polys, common) for p in parts]
        period = common
    cuts = sorted({b for p in parts for b in (p.breaks if period is None else p.breaks[1:])})
    base = pw.Pieces(tuple(cuts), ((0.0,),) * (len(cuts) + 1)) if period is None else \
        pw.Pieces((0.0, *cuts), ((0.0,),) * (len(cuts) + 1), period)
    segs = base.segs()
    values = [tuple(float(p(pw._inside(s.lo, s.hi))) for p in parts) for s in segs]
    found = list(dict.fromkeys(values))
    if len(found) > MAX_STATES:
        raise pw.Unsupported(f"more than {MAX_STATES} values")
    indicators = []
    for state in found:
        polys = tuple((1.0,) if v == state else (0.0,) for v in values)
        segs_on = [pw.Seg(s.lo, s.hi, s.origin, p) for s, p in zip(segs, polys)]
        on = pw.from_segs(segs_on, period)
        indicators.append(pw.normalize(on, None) if period is None else
                          pw.normalize(pw.const_pieces(0.0), on))
    return found, indicators


def lattice(phi: pw.Outer, x: Form) -> Form:
    """φ(x) for x over several atoms, all but at most one discrete (module docstring)."""
    x = _reduced(phi, x)
    one = x.uni()
    if one is not None or x.const_value() is not None:
        return apply(phi, x)
    per_atom: dict[int, list[pw.Uni]] = {}
    for _, fs in x.terms:
        for atom, u in fs:
            per_atom.setdefault(atom, []).append(u)
    continuous = [a for a, us in per_atom.items() if not all(u.discrete for u in us)]
    if len(continuous) > 1:
        raise pw.Unsupported(f"{phi.name} of several continuous atoms")
    discrete = sorted(a for a in per_atom if a not in continuous)
    tables = {a: (per_atom[a], *states(per_atom[a])) for a in discrete}
    combos = math.prod(len(t[1]) for t in tables.values())
    if combos > MAX_COMBOS:
        raise pw.Unsupported(f"{combos} value combinations")
    out = []
    for choice in itertools.product(*(range(len(tables[a][1])) for a in discrete)):
        value_of = {}
        for a, k in zip(discrete, choice):
            unis, found, _ = tables[a]
            value_of.update({id(u): found[k][i] for i, u in enumerate(unis)})
        terms = []
        for c, fs in x.terms:
            kept = [(a, u) for a, u in fs if a not in tables]
            c = c * math.prod(value_of[id(u)] for a, u in fs if a in tables)
            terms.append((c, tuple(kept)))
        inner = apply(phi, make_form(terms))
        picks = [(a, tables[a][2][k]) for a, k in zip(discrete, choice)]
        out.append(mul(inner, make_form([(1.0, tuple(picks))])))
    total = constant(0.0)
    for f in out:
        total = add(total, f)
    return total
