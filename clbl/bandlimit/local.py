"""The local sampling rule (docs/method.md §4.5): a subprogram evaluated at k fixed points of
the footprint and averaged, for what no closed form band-limits (a hash of lattice cells, a
loop, a chain of rules whose widths compound).

The footprint is the kernel of covariance Σ = [[σ_s², Σ_st], [Σ_st, σ_t²]] in texture space
(the inputs ``sigma`` and ``sigma_st``).  With L the Cholesky factor of Σ (L Lᵀ = Σ) and z_i
the points of a unit-covariance pattern of the kernel, the rule is

    f̂(uv) = (1/k) Σ_i f(uv + L z_i)

so the points follow the footprint's ellipse on every view, rotated and sheared as the
covariance is.  The pattern (:func:`pattern`) is a rank-1 lattice of k points in [0, 1)²
(one per row and column of a k × k grid, the generator least correlated between them),
pushed through the kernel's inverse distribution function on each axis, then whitened so that
the k points have mean 0 and covariance I exactly.  So from k = 3 the rule is exact for every
polynomial of degree 2 in uv (a constant, a ramp, the footprint's variance and its cross
term); two points lie on a line, so k = 2 has unit variance per axis but correlated axes.
Beyond that its error is a k-point quadrature's.  Each pixel turns the pattern (:func:`turn`),
so that detail finer than the points is noise rather than MSAA's bands; a turn keeps the
exactness.

Only uv moves: a subprogram that reads another per-pixel input (position, normal, view
direction) is not offered the rule (:func:`can_sample`), since clbl knows no Jacobian of those.
At a footprint of zero every point is uv itself and the rule is the subprogram exactly.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from functools import lru_cache
from statistics import NormalDist

from clbl.ir import build as B
from clbl.ir import loops
from clbl.ir import nodes as N
from clbl.ir.canonical import intern
from clbl.ir.fusion import fuse
from clbl.ir.make import make_op
from clbl.ir.mapper import IdentityMapper, input_names
from clbl.lang import types as T
from clbl.library.spec import Filter
from clbl.scene.inputs import PER_PIXEL

#: the sample counts the rule takes
SAMPLE_COUNTS = tuple(range(2, 17))
#: the points a search's per-node choice of the rule takes (``search.widths`` with ``local``):
#: one count, so that the one kernel holding every genome holds one sampled copy per node
SEARCH_SAMPLES = 4


def _inverse_cdf(kernel: str, u: float) -> float:
    """The kernel's unit-variance 1-D inverse distribution function (docs/method.md §3:
    box half-width √3, tent half-width √6, Gaussian σ 1)."""
    if kernel == Filter.BOX:
        return Filter.BOX.half_width * (2.0 * u - 1.0)
    if kernel == Filter.TENT:
        t = Filter.TENT.half_width
        return t * (math.sqrt(2.0 * u) - 1.0) if u < 0.5 else t * (1.0 - math.sqrt(2.0 - 2.0 * u))
    if kernel == Filter.GAUSS:
        return NormalDist().inv_cdf(u)
    raise ValueError(f"unknown kernel {kernel!r}")


@lru_cache(maxsize=None)
def _generator(k: int) -> int:
    """The generator g of the rank-1 lattice of k points ((i + ½)/k, ((i·g mod k) + ½)/k), one
    in each row and each column of a k × k grid: of the g coprime to k, the one whose points are
    least correlated between the axes, then farthest apart on the torus (for k = 2 the one there
    is, a diagonal pair)."""
    def correlation(ps):
        return abs(sum((p[0] - 0.5) * (p[1] - 0.5) for p in ps))

    def spread(ps):
        d = lambda a, b: min(abs(a - b), 1 - abs(a - b))  # noqa: E731
        return min(math.hypot(d(p[0], q[0]), d(p[1], q[1])) for i, p in enumerate(ps)
                   for q in ps[i + 1:])
    gens = [g for g in range(1, k) if math.gcd(g, k) == 1]
    return min(gens, key=lambda g: (round(correlation(_lattice(k, g)), 9),
                                    -round(spread(_lattice(k, g)), 9), g))


def _lattice(k: int, g: int) -> list[tuple[float, float]]:
    return [((i + 0.5) / k, ((i * g) % k + 0.5) / k) for i in range(k)]


@dataclasses.dataclass(frozen=True)
class _Whitening:
    """z = W (p − m) for the raw points p = (F⁻¹(u), F⁻¹(v)) of the lattice: m their mean, W
    the lower-triangular inverse Cholesky factor of their covariance, [[w00, 0], [w10, w11]]."""
    mean: tuple[float, float]
    w00: float
    w10: float
    w11: float


@lru_cache(maxsize=None)
def _whitening(k: int, kernel: str) -> _Whitening:
    raw = _uncentred(k, kernel)
    mx, my = (sum(p[i] for p in raw) / k for i in range(2))
    xs, ys = [p[0] - mx for p in raw], [p[1] - my for p in raw]
    sxx = sum(x * x for x in xs) / k
    sxy = sum(x * y for x, y in zip(xs, ys)) / k
    syy = sum(y * y for y in ys) / k
    a = math.sqrt(sxx)
    c = sxy / a
    d2 = syy - c * c
    if d2 <= 1e-12 * syy:  # two points are always on a line: unit variance per axis only
        return _Whitening((mx, my), 1.0 / a, 0.0, 1.0 / math.sqrt(syy))
    d = math.sqrt(d2)
    return _Whitening((mx, my), 1.0 / a, -c / (a * d), 1.0 / d)


@lru_cache(maxsize=None)
def pattern(k: int, kernel: str) -> tuple[tuple[float, float], ...]:
    """The k unit-covariance points of ``kernel`` the rule evaluates at (module docstring)."""
    if k not in SAMPLE_COUNTS:
        raise ValueError(f"the local sampling rule takes {SAMPLE_COUNTS[0]} to "
                         f"{SAMPLE_COUNTS[-1]} points, not {k}")
    w = _whitening(k, kernel)
    return tuple((w.w00 * x, w.w10 * x + w.w11 * y) for x, y in _raw_points(k, kernel))


def can_sample(e: N.Expr) -> bool:
    """Whether ``e`` varies over the pixel through uv alone (the one input the rule moves; the
    footprint, which screen derivatives read, is the pixel's own at every point)."""
    names = input_names(e)
    return "uv" in names and not (names & PER_PIXEL) - {"uv", "sigma", "sigma_st"}


def footprint_factor() -> tuple[N.Expr, N.Expr, N.Expr]:
    """(a, c, d) of the footprint's Cholesky factor L = [[a, 0], [c, d]]: a = σ_s,
    c = Σ_st / σ_s, d = sqrt(σ_t² − c²) (0 where rounding makes it negative; c = 0 where
    σ_s = 0, when Σ_st is 0 too)."""
    s, t = B.sigma()
    c = B.select(B.cmp("gt", s, B.f(0.0)), B.div(B.sigma_st(), B.call("max", s, B.f(1e-30))),
                 B.f(0.0))
    d = B.call("sqrt", B.call("max", B.sub(B.mul(t, t), B.mul(c, c)), B.f(0.0)))
    return s, c, d


class _Moved(IdentityMapper):
    def __init__(self, uv: N.Expr):
        super().__init__()
        self.uv = uv

    def map_Input(self, e):
        return self.uv if e.name == "uv" else e


def moved(e: N.Expr, offset: N.Expr) -> N.Expr:
    """``e`` with uv moved to uv + ``offset`` (a vec2)."""
    return _Moved(make_op("add", (N.Input("uv", "vec2"), offset), "vec2"))(e)


def digest(e: N.Expr) -> str:
    """A structural fingerprint of ``e`` (the same for equal programs in every process): what
    tells one sampled loop from another in a shader, as its owner."""
    index: dict[int, int] = {}
    h = hashlib.sha1()
    for n in loops.walk_all(e):
        index[id(n)] = len(index)
        parts = [type(n).__name__]
        for f in dataclasses.fields(n):
            v = getattr(n, f.name)
            if isinstance(v, N.Expr):
                parts.append(f"@{index.get(id(v), '?')}")
            elif isinstance(v, tuple) and v and isinstance(v[0], N.Expr):
                parts.append("@" + ",".join(str(index.get(id(x), "?")) for x in v))
            elif f.name != "span":
                parts.append(repr(v))
        h.update("|".join(parts).encode())
    return h.hexdigest()[:16]


def turn() -> tuple[N.Expr, N.Expr]:
    """(cos θ, sin θ) of the pattern's turn at this pixel.  A pattern the same at every pixel
    aliases as MSAA does: detail finer than its points beats against them in bands (a brick
    texture's far field drew horizontal streaks where its truth is flat grey).  Turned by an
    angle that changes from pixel to pixel, that error is noise instead, as the rotated
    supersampler's is; a turn keeps the points' mean 0 and covariance I, so the rule stays exact
    for quadratics.  θ = 2π·fract(52.98·fract(0.0671·a + 0.00584·b)) of the pixel's place in
    units of its footprint (a, b) = (uv.s/σ_s, uv.t/σ_t) (reduced modulo 1024, so float32 keeps
    its fraction far from the origin): neighbouring pixels, about one footprint apart, turn
    their patterns far apart, in an interleaved sequence rather than a random one."""
    s, t = B.sigma()
    uv = N.Input("uv", "vec2")
    place = [B.div(B.component(uv, i), B.call("max", w, B.f(1e-20))) for i, w in enumerate((s, t))]
    place = [B.sub(p, B.mul(B.f(1024.0), B.call("floor", B.mul(p, B.f(1.0 / 1024.0)))))
             for p in place]
    inner = B.call("fract", B.add(B.mul(place[0], B.f(0.06711056)),
                                  B.mul(place[1], B.f(0.00583715))))
    angle = B.mul(B.f(2.0 * math.pi), B.call("fract", B.mul(inner, B.f(52.9829189))))
    return B.call("cos", angle), B.call("sin", angle)


def _offset_map(k: int, kernel: str, spread: float) -> tuple[N.Expr, N.Expr, N.Expr, N.Expr]:
    """P = spread · L · R(θ) · W, the pixel's map from a point's centred raw coordinates
    p − m to its offset in uv (L the footprint's Cholesky factor, R the pixel's turn, W the
    pattern's whitening): (P00, P01, P10, P11).  It reads no point, so a loop over the points
    computes it once, before its first iteration (clbl.ir.loops), and moves each point by two
    multiply-adds an axis."""
    w = _whitening(k, kernel)
    w00, w10, w11 = (B.f(spread * v) for v in (w.w00, w.w10, w.w11))
    c, s = turn()
    rw00, rw01 = B.sub(B.mul(c, w00), B.mul(s, w10)), B.neg(B.mul(s, w11))
    rw10, rw11 = B.add(B.mul(s, w00), B.mul(c, w10)), B.mul(c, w11)
    a, lc, d = footprint_factor()
    return (B.mul(a, rw00), B.mul(a, rw01),
            B.add(B.mul(lc, rw00), B.mul(d, rw10)), B.add(B.mul(lc, rw01), B.mul(d, rw11)))


def _at(e: N.Expr, p: tuple[N.Expr, N.Expr, N.Expr, N.Expr], x: N.Expr, y: N.Expr) -> N.Expr:
    """``e`` at uv + P (x, y)."""
    p00, p01, p10, p11 = p
    return moved(e, N.Construct("vec2", (B.add(B.mul(p00, x), B.mul(p01, y)),
                                         B.add(B.mul(p10, x), B.mul(p11, y)))))


def _uncentred(k: int, kernel: str) -> list[tuple[float, float]]:
    """The raw points p = (F⁻¹(u), F⁻¹(v)) of the lattice."""
    return [(_inverse_cdf(kernel, u), _inverse_cdf(kernel, v))
            for u, v in _lattice(k, _generator(k))]


def _raw_points(k: int, kernel: str) -> list[tuple[float, float]]:
    """The centred raw coordinates p − m of the pattern's points (W (p − m) is :func:`pattern`)."""
    mx, my = _whitening(k, kernel).mean
    return [(x - mx, y - my) for x, y in _uncentred(k, kernel)]


def table(values, i: N.Expr) -> N.Expr:
    """Value number ``i`` (a float counter from 0) of the constants ``values``: a chain of
    selects on i, one fewer than the values (a loop's per-iteration table)."""
    out = B.f(float(values[-1]))
    for n in range(len(values) - 2, -1, -1):
        out = B.select(B.cmp("lt", i, B.f(n + 0.5)), B.f(float(values[n])), out)
    return out


def sampled(e: N.Expr, k: int, kernel: str, spread: float = 1.0) -> N.Expr:
    """``e`` by the local sampling rule: the mean of ``e`` at the k points of the footprint
    (at ``spread`` times their distance from the pixel: :func:`split`'s points carry a share of
    the footprint, not all of it).  The points are a loop that stays a loop (clbl.ir.loops), so
    the printed code holds ``e`` once rather than k times (unrolled k copies of a large
    subprogram cost about 1.6 one-sample shades a point on PoCL; as a loop, about 1.2, what the
    supersampler's loop costs).  Each iteration looks its point up by its number and moves it
    by the pixel's map (:func:`_offset_map`).  Screen derivatives are resolved before
    (clbl.bandlimit.screen): at each point they take the pixel's own footprint."""
    if not T.is_float(e.ty):
        raise ValueError(f"the local sampling rule averages float values, not {e.ty}")
    pattern(k, kernel)  # (a count out of range is refused here, by name)
    raw = _raw_points(k, kernel)
    p = _offset_map(k, kernel, spread)
    first = _at(e, p, B.f(raw[0][0]), B.f(raw[0][1]))
    owner = ("local", k, kernel, spread, digest(e))
    i, acc = N.LoopVar(owner, 0, "float"), N.LoopVar(owner, 1, e.ty)
    step = B.add(i, B.f(1.0))
    # (the first point is outside the loop: it is also the value at a zero footprint.  The
    # table is a chain of selects; computing the box's and tent's points from their number
    # instead, by F⁻¹ of the lattice, was slower at 8 points and no faster at 16 on PoCL)
    x, y = (table([q[axis] for q in raw], step) for axis in (0, 1))
    value = _at(e, p, x, y)
    loop = loops.close(owner, [B.f(0.0), first], [step, B.add(acc, value)],
                       N.Const(False, "bool"), k - 1)
    total = N.LoopOut(loop, 1, e.ty)
    # at a zero footprint every point is uv: the subprogram's own value, not a rounded mean of
    # k copies of it
    s, t = B.sigma()
    sharp = B.cmp("le", B.call("max", s, t), B.f(0.0))
    return B.select(sharp, first, B.mul(total, B.f(1.0 / k)))


def same_points(loop: N.Loop):
    """What the loops of :func:`sampled` that visit the same points share (their count, kernel
    and spread; None for other loops): the key by which clbl.ir.fusion.fuse makes the rule at
    several nodes one loop, their common subprogram evaluated once a point."""
    owner = loop.owner
    return owner[:4] if isinstance(owner, tuple) and owner and owner[0] == "local" else None


def sampled_together(root: N.Expr) -> N.Expr:
    """``root`` (interned) with the loops of the local sampling rule that visit the same points
    fused, interned again: a colour's channels sampled one node each evaluate the subprogram
    they share once a point, not once a channel."""
    return intern(fuse(root, same_points))


def split_share(k: int) -> float:
    """The share α² of the footprint's covariance that :func:`split`'s k points carry:
    1 − 1/k, so the closed forms keep Σ/k (measured: docs/method.md §4.5)."""
    return 1.0 - 1.0 / k


class _Scaled(IdentityMapper):
    """Every read of the footprint scaled: σ by ``scale`` (an IR float), Σ_st by its square."""

    def __init__(self, scale: N.Expr):
        super().__init__()
        self.scale = scale

    def map_Input(self, e):
        if e.name == "sigma":  # (σ_s, σ_t) scale by β, Σ_st by β²
            return make_op("mul", (e, self.scale), e.ty)
        if e.name == "sigma_st":
            return B.mul(e, B.mul(self.scale, self.scale))
        return e


def residual(e: N.Expr, share: float) -> N.Expr:
    """``e`` band-limited under the footprint (1 − ``share``)·Σ in place of Σ: every read of
    the footprint scaled (σ by β = √(1 − share), Σ_st by β²; a negative share widens it)."""
    if not share < 1.0:
        raise ValueError(f"the footprint's share must be below 1, not {share!r}")
    return _Scaled(B.f(math.sqrt(1.0 - share)))(e)


def scaled(e: N.Expr, scale: N.Expr) -> N.Expr:
    """``e`` band-limited under the footprint scale²·Σ, ``scale`` a float of the program (a
    kernel parameter: one program for several scales, clbl.ga.search's faded fallbacks)."""
    return _Scaled(scale)(e)


def split(e: N.Expr, k: int, kernel: str) -> N.Expr:
    """A band-limited program ``e`` (one that reads the footprint) split between points and
    closed forms: its mean at k points carrying α² = :func:`split_share` of the footprint,
    each point's ``e`` band-limited under the rest, (1 − α²)·Σ.  Under a Gaussian the split is
    exact, G_Σ = G_{α²Σ} * G_{(1−α²)Σ}; the closed forms then work at a smaller footprint, where
    their error is smaller, and the points average a smoother function than the shader, whose
    detail beyond the points is already blurred away (docs/method.md §4.5)."""
    share = split_share(k)
    return sampled(residual(e, share), k, kernel, math.sqrt(share))
