"""The footprint's cross term in a product of two periodic factors (docs/piecewise.md, "Products
under a rotated footprint").

A recognized subprogram's blur (clbl.bandlimit.recognize.emit) is a sum of products
c · Π U_i(a_i), each factor blurred on its own: exact where the atoms a_i are independent under
the footprint, which they are not on a rotated or sheared view.  A checker seen at 45° has a
footprint elongated along a diagonal of its squares, and the truth keeps the checks along
that diagonal, which a separable blur greys out.

For a term c · P(a_1) · Q(a_2) of two periodic parts (Fourier coefficients F_ν by frequency
ν, cycles per unit of the atom; the atoms' variances and covariance under the footprint Σ from
their gradients, v_i = ∇a_iᵀ Σ ∇a_i, c_12 = ∇a_1ᵀ Σ ∇a_2) the Gaussian expectation is,
harmonic by harmonic,

    E[P Q] = Σ_{ν1,ν2} F_ν1 G_ν2 e^{2πi(ν1 a_1 + ν2 a_2)} e^{−2π²(ν1² v_1 + ν2² v_2 + 2 ν1 ν2 c_12)}

and the separable blur is the same sum at c_12 = 0.  Summed over the form's terms on the same
two atoms, the bilinear part's spectrum is C⁺(ν1, ν2) = Σ c F_ν1 G_ν2 and
C⁻(ν1, ν2) = Σ c F_ν1 conj(G_ν2) (ν1, ν2 > 0; the rest are conjugates), and the correction
added to the separable blur is the difference over the harmonics kept (:func:`spectrum`):

    Δ = 2 Σ Re[C⁺ e^{2πi(ν1 a_1 + ν2 a_2)}](E⁺ − E⁰) + Re[C⁻ e^{2πi(ν1 a_1 − ν2 a_2)}](E⁻ − E⁰),
    E^± = e^{−2π²(ν1² v_1 + ν2² v_2 ± 2 ν1 ν2 c_12)},  E⁰ = e^{−2π²(ν1² v_1 + ν2² v_2)}

The spectrum is the function's, not the spelling's: forms that split one pattern into other
products give the same C±, so equivalent spellings keep the same harmonics.

Every exponent is at most 0 (|c_12| ≤ √(v_1 v_2)), so nothing overflows at any footprint.  Δ
is 0 where c_12 is (the footprint's axes are the atoms'), so an axis-aligned view's blur is
unchanged.

What it is exact for, and what not:
- under the Gaussian (the truth's pixel filter), a product of two periodic parts of linear
  atoms, to the truncation of the harmonics: for a square wave times a square wave or a
  sawtooth, at most about 0.035 off (values of range 1) just past WIDE periods with ρ → ±1,
  0.011 at 0.1 periods and 0.005 at 0.2, where the separable blur is 0.08–0.19 off
  (tests/test_cross.py, against a correlated Monte Carlo blur).  A checker keeps (1, 1),
  (1, 3), (3, 1), (3, 3); five and seven odd harmonics a part (9 and 16 pairs) bring 0.020
  at 0.05 periods to 0.014 and 0.011, which their cost does not repay; a sawtooth, whose
  harmonics fall off slowly, keeps 1 and 2, and a square wave times a sawtooth is only a
  little nearer the truth than the separable blur (0.08–0.10 worst against 0.09–0.14);
- narrower than that the truncated series would ring (the harmonics left out are not yet
  damped), and a separable blur is nearly right (the correlation moves only the corners of a
  square): the correction fades in linearly from NARROW to WIDE periods (of the first
  frequency left out) of the narrower atom and is 0 below;
- the box and tent take the Gaussian's correction, variance-matched (their own 2-D kernel is
  the pixel's, sheared by the view, which Σ alone does not fix); their separable part stays
  exact;
- a term with a third factor that varies over the footprint (a noise's octave), or with both
  parts on one atom, keeps the separable blur, as do the aperiodic parts' products with the
  periodic ones; a factor of the frame's values (a uniform colour) scales its correction.
"""

from __future__ import annotations

import math

from clbl.bandlimit import forms as F
from clbl.bandlimit import piecewise as pw
from clbl.bandlimit import pwblur
from clbl.bandlimit.derivatives import Derivative
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.make import make_op
from clbl.ir.mapper import input_names
from clbl.scene.inputs import PER_PIXEL

#: the harmonics of an atom pair's bilinear part the correction keeps (0: none, the separable
#: blur; bench/cross.py): on each atom the KEPT frequencies of the largest marginal
#: Σ_ν2 |C(ν1, ν2)|, each at least KEEP_SHARE of the largest, from each part's first SERIES
#: harmonics, and every pair of them.  Chosen from the pair's whole spectrum, not per term, so
#: that two spellings whose forms split one function into other products (a tile's colour
#: and its grout) keep the same harmonics, and by size, not by index, so that a part written
#: over two of its periods or on a rescaled atom keeps the same frequencies
KEPT, KEEP_SHARE, SERIES = 2, 0.1, 24
#: the narrower atom's width, in periods of the first frequency left out on it, where the
#: correction starts and where it is whole: narrower, what is left out is not yet damped
#: (a checker leaves out its fifth harmonic: 0.02 to 0.04 periods of its squares)
NARROW, WIDE = 0.1, 0.2

Spectrum = list[tuple[float, float, complex, complex]]


def periodic_pairs(form: F.Form, frame: frozenset[int] | set[int] = frozenset()
                   ) -> list[tuple[int, int, int]]:
    """(term, factor i, factor j) of each term with two factors that have a periodic part, on
    two different atoms, and no other factor but of the atoms in ``frame`` (values of the
    frame: a uniform colour scales the pattern; a third factor that varies over the footprint
    would multiply that term's correction alone, and such terms keep the separable blur)."""
    out = []
    for t, (_, fs) in enumerate(form.terms):
        periodic = [i for i, (a, u) in enumerate(fs) if u.per is not None and a not in frame]
        others = [a for i, (a, _) in enumerate(fs) if i not in periodic]
        if (len(periodic) == 2 and fs[periodic[0]][0] != fs[periodic[1]][0]
                and all(a in frame for a in others)):
            out.append((t, periodic[0], periodic[1]))
    return out


def _harmonics(p: pw.Pieces) -> dict[float, complex]:
    """A periodic part's Fourier coefficients F_ν = (a − ib)/2 by frequency ν (cycles per unit
    of its atom), ν = h / period, h = 1..SERIES."""
    period = p.period
    assert period is not None, "a periodic part"
    series = pwblur.fourier(pwblur.unit_period(p), SERIES)
    return {round(h / period, 9): complex(0.5 * a, -0.5 * b)
            for h, (a, b) in enumerate(series, start=1)}


def spectrum(products) -> tuple[Spectrum, tuple[float, float]]:
    """The kept two-dimensional harmonics (ν1, ν2, C⁺, C⁻) of Σ c · P(x1) · Q(x2) over
    ``products`` (c, P, Q): C⁺ the coefficient of e^{2πi(ν1 x1 + ν2 x2)}, C⁻ of
    e^{2πi(ν1 x1 − ν2 x2)}, ν1, ν2 > 0 (their conjugates are the other half); and on each
    atom the first frequency left out (inf where none is)."""
    plus: dict[tuple[float, float], complex] = {}
    minus: dict[tuple[float, float], complex] = {}
    for c, p, q in products:
        hp, hq = _harmonics(p), _harmonics(q)
        for n1, f1 in hp.items():
            for n2, f2 in hq.items():
                plus[(n1, n2)] = plus.get((n1, n2), 0j) + c * f1 * f2
                minus[(n1, n2)] = minus.get((n1, n2), 0j) + c * f1 * f2.conjugate()
    chosen, left = [], []
    for axis in (0, 1):
        marginal: dict[float, float] = {}
        for key in plus:
            marginal[key[axis]] = marginal.get(key[axis], 0.0) + abs(plus[key]) + abs(minus[key])
        top = max(marginal.values(), default=0.0)
        if top == 0.0:
            return [], (math.inf, math.inf)
        order = sorted(marginal, key=lambda n: (-round(marginal[n] / top, 6), n))
        keep = sorted(n for n in order[:KEPT] if marginal[n] >= KEEP_SHARE * top)
        chosen.append(keep)
        rest = [n for n in marginal if n not in keep and marginal[n] > 1e-9 * top]
        left.append(min(rest, default=math.inf))
    terms = [(n1, n2, plus[(n1, n2)], minus[(n1, n2)]) for n1 in chosen[0] for n2 in chosen[1]]
    return terms, (left[0], left[1])


def correction(ops, kept: tuple[Spectrum, tuple[float, float]], x1, x2, v1, v2, cov):
    """Δ of the module docstring over the harmonics :func:`spectrum` keeps, at the atoms'
    values x1, x2 (their means), variances v1, v2 and covariance ``cov`` (in the atoms' units),
    faded in between NARROW and WIDE."""
    terms, left = kept
    if not terms:
        return ops.c(0.0)
    waves = [_waves(ops, sorted({t[0] for t in terms}), x1),
             _waves(ops, sorted({t[1] for t in terms}), x2)]

    def wave(n: float, axis: int):
        return waves[axis][n]

    k = ops.c(-2.0 * math.pi ** 2)
    parts = []
    for n1, n2, c_plus, c_minus in terms:
        (ca, sa), (cb, sb) = wave(n1, 0), wave(n2, 1)
        # Re[C e^{i(α ± β)}] = Re C cos(α ± β) − Im C sin(α ± β)
        cos_p, sin_p = ops.sub(ops.mul(ca, cb), ops.mul(sa, sb)), ops.add(ops.mul(sa, cb),
                                                                          ops.mul(ca, sb))
        cos_m, sin_m = ops.add(ops.mul(ca, cb), ops.mul(sa, sb)), ops.sub(ops.mul(sa, cb),
                                                                          ops.mul(ca, sb))
        base = ops.add(ops.mul(ops.c(n1 * n1), v1), ops.mul(ops.c(n2 * n2), v2))
        shift = ops.mul(ops.c(2.0 * n1 * n2), cov)
        e0 = ops.exp(ops.mul(k, base))
        e_plus = ops.sub(ops.exp(ops.mul(k, ops.add(base, shift))), e0)
        e_minus = ops.sub(ops.exp(ops.mul(k, ops.sub(base, shift))), e0)
        re_plus = ops.sub(ops.mul(ops.c(c_plus.real), cos_p), ops.mul(ops.c(c_plus.imag), sin_p))
        re_minus = ops.sub(ops.mul(ops.c(c_minus.real), cos_m),
                           ops.mul(ops.c(c_minus.imag), sin_m))
        parts.append(ops.add(ops.mul(re_plus, e_plus), ops.mul(re_minus, e_minus)))
    delta = ops.mul(ops.c(2.0), pwblur._sum(ops, parts))
    fade = ops.min(ops.c(1.0), ops.max(ops.c(0.0), ops.div(
        ops.sub(narrow(ops, left, v1, v2), ops.c(NARROW * NARROW)),
        ops.c(WIDE * WIDE - NARROW * NARROW))))
    return ops.mul(fade, delta)


def _waves(ops, frequencies: list[float], x) -> dict[float, tuple]:
    """(cos, sin) of 2π ν x for each frequency: where every one is a whole multiple of the
    lowest, ν₀, from one cosine and sine of 2π fract(ν₀ x) by the addition theorem; else each
    from its own phase (reduced by fract first, so that a large x keeps its digits)."""
    low = frequencies[0]
    multiples = [n / low for n in frequencies]
    if all(abs(m - round(m)) < 1e-9 for m in multiples):
        theta = ops.mul(ops.fract(ops.mul(x, ops.c(low))), ops.c(pwblur.TWO_PI))
        c1, s1 = ops.cos(theta), ops.sin(theta)
        wanted = {round(m): n for m, n in zip(multiples, frequencies)}
        out, c, s = {}, c1, s1
        for m in range(1, max(wanted) + 1):
            if m in wanted:
                out[wanted[m]] = (c, s)
            c, s = ops.sub(ops.mul(c, c1), ops.mul(s, s1)), ops.add(ops.mul(s, c1),
                                                                    ops.mul(c, s1))
        return out
    out = {}
    for n in frequencies:
        r = ops.mul(ops.fract(ops.mul(x, ops.c(n))), ops.c(pwblur.TWO_PI))
        out[n] = (ops.cos(r), ops.sin(r))
    return out


def narrow(ops, left: tuple[float, float], v1, v2):
    """The narrower atom's squared width in periods of the first frequency left out on it
    (where none is, the correction is whole at any footprint: a frequency so high that the
    fade is 1 wherever the width is not 0)."""
    n1, n2 = (n if math.isfinite(n) else 1e6 for n in left)
    return ops.min(ops.mul(v1, ops.c(n1 * n1)), ops.mul(v2, ops.c(n2 * n2)))


class _Footprint:
    """The atoms' variances ∇aᵀ Σ ∇a and covariances ∇a_iᵀ Σ ∇a_j under the footprint (IR,
    B.ZERO where statically zero), from forward-mode derivatives (clbl.bandlimit.derivatives),
    each atom's gradient taken once and only for the atoms asked about."""

    def __init__(self, atoms: tuple[N.Expr, ...]):
        self.atoms, self.derivative = atoms, Derivative()
        self.grads: dict[int, tuple[N.Expr, N.Expr]] = {}
        self.covs: dict[tuple[int, int], N.Expr] = {}

    def _grad(self, i: int) -> tuple[N.Expr, N.Expr]:
        if i not in self.grads:
            self.grads[i] = self.derivative(self.atoms[i])
        return self.grads[i]

    def cov(self, i: int, j: int) -> N.Expr:
        """∇a_iᵀ Σ ∇a_j (i = j: a_i's variance)."""
        if (i, j) not in self.covs:
            self.covs[(i, j)] = self._cov(i, j)
        return self.covs[(i, j)]

    def _cov(self, i: int, j: int) -> N.Expr:
        (ds1, dt1), (ds2, dt2) = self._grad(i), self._grad(j)
        ss, st = B.sigma()
        terms = [B.mul(B.mul(ds1, ds2), B.mul(ss, ss)), B.mul(B.mul(dt1, dt2), B.mul(st, st)),
                 B.mul(B.add(B.mul(ds1, dt2), B.mul(dt1, ds2)), B.sigma_st())]
        total = B.ZERO
        for t in terms:
            if not B.is_zero(t):
                total = t if B.is_zero(total) else B.add(total, t)
        return total


def corrected(form: F.Form, separable: N.Expr, atoms, original_atoms, factor) -> N.Expr:
    """``separable`` (emit's blur of ``form`` at the band-limited ``atoms``) plus, for each pair
    of atoms, the cross-term correction of the bilinear part of the form's products on them
    (:func:`periodic_pairs`; one spectrum per pair and per product of frame values scaling it,
    ``factor(atom, uni)`` their value); the gradients are of the shader's own atoms
    (``original_atoms``).  ``separable`` itself where no term has such a pair or no pair's
    covariance can be non-zero."""
    frame = {k for k, a in enumerate(original_atoms) if not input_names(a) & PER_PIXEL}
    found = periodic_pairs(form, frame) if KEPT > 0 else []
    if not found:
        return separable
    footprint = _Footprint(tuple(original_atoms))
    groups: dict[tuple, list] = {}
    for t, i, j in found:
        c, fs = form.terms[t]
        (a1, u1), (a2, u2) = sorted((fs[i], fs[j]), key=lambda f: f[0])
        scale = tuple(f for m, f in enumerate(fs) if m not in (i, j))
        if not B.is_zero(footprint.cov(a1, a2)):
            groups.setdefault((a1, a2, scale), []).append((c, u1.per, u2.per))
    ops = pwblur.IROps()
    total = separable
    for (a1, a2, scale), products in groups.items():
        kept = spectrum(products)
        if not kept[0]:
            continue
        v1, v2, cov = footprint.cov(a1, a1), footprint.cov(a2, a2), footprint.cov(a1, a2)
        delta = correction(ops, kept, atoms[a1], atoms[a2], v1, v2, cov)
        for a, u in scale:
            delta = B.mul(delta, factor(a, u))
        # (only where the footprint correlates the atoms and the fade has begun: a lazy
        # branch, so the axis-aligned views and the near field skip the harmonics)
        wide = B.cmp("gt", narrow(ops, kept[1], v1, v2), B.f(NARROW * NARROW))
        live = make_op("and", (B.cmp("gt", B.call("abs", cov), B.ZERO), wide), "bool")
        total = B.add(total, B.lazy(live, delta, B.ZERO))
    return total
