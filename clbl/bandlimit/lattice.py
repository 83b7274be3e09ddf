"""The cell rule (docs/method.md §4.6): a subprogram drawn on a lattice of cells (value and
gradient noise, a shape or a line inside each cell, cells of a hash), integrated cell by cell
over the footprint instead of at k points that ignore the cells.

An *axis* of the lattice is a scalar X that a quantizer (floor, ceil, trunc, round, a float
to int conversion) or ``fract`` reads, or x / c where ``mod(x, c)`` reads x with c the same at
every pixel, or a component of the argument of a builtin drawn on the unit lattice (pnoise: a
shader's octaves of clbl's own noise are lattices as much as its hand-written hashes are), and
that varies with the pixel continuously: the cells are unit intervals of X (bounded at the
integers, or at the half-integers for the roundings).
A *site* is a float node whose value depends on one or two axes and through which every use
of them passes (it dominates them in the DAG): an octave of noise, a Voronoi colour.  Under
the footprint, X's spread is σ_X² = J Σ Jᵀ (J = ∂X/∂uv, forward-mode, Σ the footprint's
covariance).  Per axis the kernel's mass on each cell of a window of three (the pixel's cell
and its neighbours) and the kernel's mean and variance restricted to that cell are closed
forms (:func:`restricted`), and

    f̂ ≈ Σ_cells m_x m_y · f(centroid of the kernel in the cell) + (1 − Σ m) · mean(f)

with the pixel's own cell evaluated at the four points centroid ± the restricted deviation
per axis (two in 1-D), the rest at their centroids: 12 evaluations of the site in 2-D, 4 in
1-D.  The point of X-space is reached by moving uv by Σ Jᵀ (J Σ Jᵀ)⁻¹ (c − X), the
conditional mean of uv given X = c under the footprint, exact for a lattice affine in uv.
The mass beyond the window takes the site's own mean, measured on the site by numpy over a
wide area of uv (:func:`measured_mean`), so that an octave fades to its mean, not to the mean
of nine cells, as the footprint passes its cell size.

What it is exact for, and what not:
- a function linear in X within each cell (a cell colour, a ramp per cell), for any footprint
  whose three-cell window holds the kernel and whose lattice axes are independent under it
  (J Σ Jᵀ diagonal: an axis-aligned grid seen without rotation); the pixel's own cell is
  exact for cubics in X per axis;
- the axes' correlation (a grid seen rotated, a rotated lattice) is dropped from the masses
  (it is kept in the move of uv); the kernel projected on an axis is taken as the 1-D kernel
  of the same variance; an X not affine in uv (rings, a warped domain) is linearised at the
  pixel;
- an edge inside a cell (a Voronoi border, a disc) is sampled at the cell's points, not
  blurred; the mean beyond the window is the site's mean over the whole plane, not near the
  pixel.
At a footprint of zero the rule is the site itself.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from clbl.bandlimit import local
from clbl.builtins import BUILTINS
from clbl.bandlimit.cells import Analysis, Substitute, quantized
from clbl.bandlimit.derivatives import Derivative
from clbl.bandlimit.primitives import TINY_W
from clbl.bandlimit.rules import Options, prim
from clbl.ir import build as B
from clbl.ir import loops
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.ir.mapper import depending, input_names, walk
from clbl.lang import types as T
from clbl.library.spec import Filter
from clbl.scene.inputs import DEFAULT_TIME, PER_PIXEL, TYPES

#: the window's cells per side of the pixel's own
WINDOW = 1
#: a target point's distance from its cell's bounds, in cells (so that the quantizers of the
#: moved point compute that cell)
INSIDE = 1e-3
#: the points and area of uv the site's mean is measured on (numpy, a fixed seed)
MEAN_POINTS = 4096
MEAN_SPAN = 256.0


def _per_node(fn):
    """``fn`` of one IR node, remembered for the last few nodes by identity (a search asks for
    a shader's sites and mean once per fallback it tries; each costs numpy evaluations at
    MEAN_POINTS points).  The nodes are kept, so an id is never reused while remembered."""
    last: list[tuple[N.Expr, object]] = []

    @functools.wraps(fn)
    def remembered(e: N.Expr):
        for node, result in last:
            if node is e:
                return result
        result = fn(e)
        last.insert(0, (e, result))
        del last[16:]
        return result
    return remembered


def evaluations(axes: int) -> int:
    """How many times the rule evaluates a site of ``axes`` axes: the window's cells, the
    pixel's own at 2 points per axis."""
    return (2 * WINDOW + 1) ** axes - 1 + 2 ** axes


# ---------------------------------------------------------------- the lattice and its sites

def axes(root: N.Expr) -> dict[tuple, tuple[N.Expr, float]]:
    """key → (X, offset of its cells' bounds) for every axis of ``root`` (module docstring): a
    float that a quantizer, fract or mod by a frame value reads, that reads uv continuously and
    whose derivative is not 0."""
    return {k: (x, offset) for k, (x, offset, _) in _axes(root).items()}


def _readings(e: N.Expr) -> list[tuple[tuple, N.Expr, float, N.Expr]]:
    """(key, X, offset, base) for each X that ``e`` reads as cells (base: the value of the
    shader X is computed from): a quantizer of X, fract(X), mod(x, c) of a c the same at every
    pixel (X = x / c, cells of width c in x), or each component of the argument of a builtin
    drawn on its unit lattice (``Builtin.lattice``: pnoise(p) reads p.x and p.y as cells)."""
    q = quantized(e)
    if q is not None:
        return [((id(q[0]),), q[0], q[1], q[0])]
    if not isinstance(e, N.Call):
        return []
    if e.ty == "float" and e.fn == "fract":
        return [((id(e.args[0]),), e.args[0], 0.0, e.args[0])]
    if (e.ty == "float" and e.fn == "mod" and len(e.args) == 2
            and e.args[1].ty == "float" and not input_names(e.args[1]) & PER_PIXEL):
        x, c = e.args
        over = x if isinstance(c, N.Const) and c.value == 1.0 else B.div(x, c)
        return [((id(x), id(c)), over, 0.0, x)]
    if e.fn in BUILTINS and BUILTINS[e.fn].lattice:
        p = e.args[0]
        return [((id(p), "component", i), B.component(p, i) if T.size(p.ty) > 1 else p, 0.0, p)
                for i in range(T.size(p.ty))]
    return []


def _axes(root: N.Expr) -> dict[tuple, tuple[N.Expr, float, list[N.Expr]]]:
    """:func:`axes`, each with the quantizers, fracts and mods that read it.  An axis whose
    derivative is 0 at every point of :func:`_points_of` is none (the hash of a cell's centre
    p − (p − centre) varies with uv as the IR is written, but not in value)."""
    info = Analysis(root)
    varies = depending(root, lambda e: isinstance(e, N.Input) and e.name in PER_PIXEL)
    d = Derivative()
    found: dict[tuple, tuple[N.Expr, float, list[N.Expr]]] = {}
    refused: set[tuple] = set()
    for e in walk(root):
        for key, x, offset, base in _readings(e):
            if key in found:
                found[key][2].append(e)
            elif key not in refused:
                if (id(base) in varies and info.axes.get(id(base), {}) is None
                        and "uv" in input_names(x) and _moves(d(x))):
                    found[key] = (x, offset, [e])  # (a hash of a chosen cell varies, not with uv)
                else:
                    refused.add(key)
    return found


def _moves(gradient: tuple[N.Expr, N.Expr]) -> bool:
    """Whether a derivative (∂/∂s, ∂/∂t) is other than 0 at some point of uv."""
    if all(B.is_zero(g) for g in gradient):
        return False
    for g in gradient:
        if B.is_zero(g):
            continue
        with np.errstate(all="ignore"):
            values = np.asarray(evaluate_ir(g, _points_of(g)), np.float64)
        if np.any(np.abs(values[np.isfinite(values)]) > 0.0):
            return True
    return False


def dominators(root: N.Expr) -> tuple[dict[int, N.Expr | None], dict[int, int]]:
    """(id → immediate dominator, id → depth in the dominator tree) of the nodes of ``root``
    (loop bodies are not entered): the dominator of a node is the lowest node every path from
    the root to it passes through."""
    order = list(reversed(walk(root)))  # parents before children
    parents: dict[int, list[N.Expr]] = {}
    for e in order:
        for c in e.children():
            parents.setdefault(id(c), []).append(e)
    idom: dict[int, N.Expr | None] = {id(root): None}
    depth = {id(root): 0}
    for e in order:
        if e is root:
            continue
        ps = parents[id(e)]
        d = ps[0]
        for p in ps[1:]:
            d = _meet(d, p, idom, depth)
        idom[id(e)] = d
        depth[id(e)] = depth[id(d)] + 1
    return idom, depth


@_per_node
def sites(root: N.Expr) -> list[tuple[N.Expr, tuple[tuple[N.Expr, float], ...]]]:
    """The sites of ``root`` the rule takes (module docstring), none inside another, each with
    its one or two axes: from each axis, the highest node up its dominators that dominates no
    more than two axes, is a float value (not a loop's state) and can be sampled (reads no
    per-pixel input but uv).  High, so that what a cell draws (a line's smoothstep of its
    distance, a colour chosen by a Voronoi cell) is inside the site and integrated, not its
    distance alone."""
    found = _axes(root)
    if not found:
        return []
    idom, depth = dominators(root)
    chains: dict[tuple, list[N.Expr]] = {}
    count: dict[int, int] = {}
    for i, (_, _, readers) in found.items():
        # from the lowest node over every read of the axis as cells (not over its uses in
        # other axes: an octave's p·2 is the next octave's axis)
        low = readers[0]
        for r in readers[1:]:
            low = _meet(low, r, idom, depth)
        chain = []
        d: N.Expr | None = low
        while d is not None:
            chain.append(d)
            count[id(d)] = count.get(id(d), 0) + 1
            d = idom[id(d)]
        chains[i] = chain
    held: dict[int, list] = {}
    for i, chain in chains.items():
        for d in chain:
            held.setdefault(id(d), []).append(found[i][:2])
    chosen: dict[int, N.Expr] = {}
    for chain in chains.values():
        best = None
        for d in chain:
            if count[id(d)] > 2:
                break
            if T.is_float(d.ty) and not isinstance(d, N.Loop) and local.can_sample(d):
                best = d
        if best is not None:
            chosen[id(best)] = best
    outer = sorted(chosen.values(), key=lambda d: depth[id(d)])
    kept: list[N.Expr] = []
    for d in outer:  # none inside another (a site's whole chain to the root is its own)
        if not any(_above(c, d, idom) for c in kept):
            kept.append(d)
    return [(d, tuple(held[id(d)])) for d in kept]


def _meet(a: N.Expr, b: N.Expr, idom, depth) -> N.Expr:
    """The lowest node that dominates both ``a`` and ``b``."""
    while a is not b:
        if depth[id(a)] >= depth[id(b)]:
            a = idom[id(a)]
        else:
            b = idom[id(b)]
    return a


def _above(c: N.Expr, d: N.Expr, idom) -> bool:
    """Whether ``c`` dominates ``d``."""
    while d is not None:
        if d is c:
            return True
        d = idom[id(d)]
    return False


# ---------------------------------------------------------------- the kernel within a cell

_SQRT2PI = math.sqrt(2.0 * math.pi)


def _partial(kernel: str, z: N.Expr) -> tuple[N.Expr, N.Expr, N.Expr]:
    """(∫ k, ∫ x k, ∫ x² k) of the unit-variance kernel from −∞ to z."""
    if kernel == Filter.GAUSS:
        z = B.call("clamp", z, B.f(-40.0), B.f(40.0))
        cdf = prim("step0", z, B.ONE, Options("gauss"))  # Φ(z)
        pdf = B.mul(B.f(1.0 / _SQRT2PI), B.call("exp", B.mul(B.f(-0.5), B.mul(z, z))))
        return cdf, B.neg(pdf), B.sub(cdf, B.mul(z, pdf))
    if kernel == Filter.BOX:
        a = Filter.BOX.half_width
        u = B.call("clamp", B.mul(z, B.f(1.0 / a)), B.f(-1.0), B.f(1.0))
        u2 = B.mul(u, u)
        return (B.mul(B.add(u, B.ONE), B.f(0.5)), B.mul(B.sub(u2, B.ONE), B.f(a / 4.0)),
                B.mul(B.add(B.mul(u2, u), B.ONE), B.f(a * a / 6.0)))
    if kernel == Filter.TENT:
        a = Filter.TENT.half_width
        u = B.call("clamp", B.mul(z, B.f(1.0 / a)), B.f(-1.0), B.f(1.0))
        n = B.neg(B.call("abs", u))  # the left half's formulas at −|u|; the right by symmetry
        n2 = B.mul(n, n)
        n3 = B.mul(n2, n)
        m0 = B.mul(B.f(0.5), B.mul(B.add(n, B.ONE), B.add(n, B.ONE)))
        m1 = B.add(B.add(B.mul(n2, B.f(0.5)), B.mul(n3, B.f(1.0 / 3.0))), B.f(-1.0 / 6.0))
        m2 = B.add(B.add(B.mul(n3, B.f(1.0 / 3.0)), B.mul(B.mul(n3, n), B.f(0.25))),
                   B.f(1.0 / 12.0))
        right = B.cmp("gt", u, B.ZERO)
        m0 = B.select(right, B.sub(B.ONE, m0), m0)
        m2 = B.select(right, B.sub(B.f(1.0 / 6.0), m2), m2)
        return m0, B.mul(m1, B.f(a)), B.mul(m2, B.f(a * a))
    raise ValueError(f"unknown kernel {kernel!r}")


def restricted(kernel: str, lo: N.Expr, hi: N.Expr) -> tuple[N.Expr, N.Expr, N.Expr]:
    """(mass, mean, variance) of the unit-variance kernel on [lo, hi] (the mean is the middle
    and the variance 0 where the mass is 0)."""
    (a0, a1, a2), (b0, b1, b2) = _partial(kernel, lo), _partial(kernel, hi)
    mass = B.sub(b0, a0)
    some = B.cmp("gt", mass, B.f(1e-12))
    safe = B.call("max", mass, B.f(1e-12))
    mean = B.select(some, B.div(B.sub(b1, a1), safe), B.mul(B.add(lo, hi), B.f(0.5)))
    var = B.call("max", B.sub(B.div(B.sub(b2, a2), safe), B.mul(mean, mean)), B.ZERO)
    return mass, mean, B.select(some, var, B.ZERO)


# ---------------------------------------------------------------- the rule

def _vec(e: N.Expr, i: int) -> N.Expr:
    return B.ZERO if B.is_zero(e) else B.component(e, i)


def _points_of(e: N.Expr) -> dict[str, np.ndarray]:
    """The inputs ``e`` reads at MEAN_POINTS points of uv spread over a square of side
    2·MEAN_SPAN (a fixed seed), the frame's at their defaults (time DEFAULT_TIME, a light from
    above), the footprint 0."""
    rng = np.random.default_rng(0)
    n = MEAN_POINTS
    inputs: dict[str, np.ndarray] = {
        "uv": rng.uniform(-MEAN_SPAN, MEAN_SPAN, (n, 2)).astype(np.float32)}
    for name in sorted(input_names(e) - {"uv"}):
        size = T.size(TYPES.get(name, "float"))
        if name == "time":
            inputs[name] = np.full(n, DEFAULT_TIME, np.float32)
        elif name == "light_dir":
            inputs[name] = np.tile(np.array([0.0, 0.0, 1.0], np.float32), (n, 1))
        else:
            inputs[name] = np.zeros((n, size) if size > 1 else n, np.float32)
    return inputs


@_per_node
def measured_mean(e: N.Expr) -> list[float] | None:
    """The mean of ``e`` over the points of :func:`_points_of`, per component; None where it
    is not finite or ``e`` does not read uv."""
    if "uv" not in input_names(e):
        return None
    inputs = _points_of(e)
    n = MEAN_POINTS
    with np.errstate(all="ignore"):
        values = np.asarray(evaluate_ir(e, inputs), np.float64).reshape(n, -1)
    finite = np.isfinite(values).all(axis=1)
    if finite.mean() < 0.99:
        return None
    return [float(v) for v in values[finite].mean(axis=0)]


class _Axis:
    """One axis of a site under the footprint: its value X, J Σ Jᵀ's row, Σ Jᵀ, and per
    offset of the window (mass, centroid, deviation, lower and upper bound) in X."""

    def __init__(self, x: N.Expr, offset: float, kernel: str):
        ds, dt = Derivative()(x)
        self.x, self.j = x, (_vec(ds, 0), _vec(dt, 0))
        s, t = B.sigma()
        st = B.sigma_st()
        a, b = self.j
        self.g = (B.add(B.mul(B.mul(s, s), a), B.mul(st, b)),
                  B.add(B.mul(st, a), B.mul(B.mul(t, t), b)))  # Σ Jᵀ
        self.kernel = kernel
        self.low = B.add(B.call("floor", B.sub(x, B.f(offset))), B.f(offset))

    def covariance(self, other: "_Axis") -> N.Expr:
        return B.add(B.mul(self.j[0], other.g[0]), B.mul(self.j[1], other.g[1]))

    def window(self) -> dict[int, tuple[N.Expr, ...]]:
        w = B.call("max", B.call("sqrt", B.call("max", self.covariance(self), B.ZERO)),
                   B.f(TINY_W))
        per: dict[int, tuple[N.Expr, ...]] = {}
        for o in range(-WINDOW, WINDOW + 1):
            lo = B.add(self.low, B.f(float(o)))
            hi = B.add(lo, B.ONE)
            mass, mu, v = restricted(self.kernel, B.div(B.sub(lo, self.x), w),
                                     B.div(B.sub(hi, self.x), w))
            per[o] = (mass, B.add(self.x, B.mul(w, mu)), B.mul(w, B.call("sqrt", v)), lo, hi)
        return per


def _inverse(cov: list[list[N.Expr]]) -> list[list[N.Expr]]:
    """The inverse of J Σ Jᵀ (1×1 or 2×2), regularised where the axes are (nearly) collinear
    or the footprint is 0."""
    if len(cov) == 1:
        return [[B.div(B.ONE, B.call("max", cov[0][0], B.f(1e-30)))]]
    (a, b), (c, d) = cov
    det = B.call("max", B.sub(B.mul(a, d), B.mul(b, c)),
                 B.add(B.mul(B.f(1e-6), B.mul(a, d)), B.f(1e-30)))
    return [[B.div(d, det), B.neg(B.div(b, det))], [B.neg(B.div(c, det)), B.div(a, det)]]


def _points(n: int) -> list[tuple[tuple[int, ...], tuple[int, ...], float]]:
    """(window offset per axis, sign of the deviation per axis (0: the centroid), share of the
    cell's mass) of each point, the pixel's own cell first."""
    own, others = [], []
    for cell in np.ndindex(*([2 * WINDOW + 1] * n)):
        cell = tuple(int(o) - WINDOW for o in cell)
        if any(cell):
            others.append((cell, (0,) * n, 1.0))
        else:
            own += [(cell, tuple(2 * int(q) - 1 for q in signs), 0.5 ** n)
                    for signs in np.ndindex(*([2] * n))]
    return own + others


def _point(e: N.Expr, axes_: list[_Axis], inverse, chosen, signs, share) -> tuple:
    """(weight, value) of the point in the cells ``chosen`` (per axis, its window entry),
    ``signs`` (per axis, an expression: −1, 0 or 1 deviations from the centroid)."""
    weight, delta = share, []
    for axis, (mass, centre, dev, lo, hi), sign in zip(axes_, chosen, signs):
        weight = B.mul(weight, mass)
        target = B.call("clamp", B.add(centre, B.mul(sign, dev)), B.add(lo, B.f(INSIDE)),
                        B.sub(hi, B.f(INSIDE)))
        delta.append(B.sub(target, axis.x))
    move = [B.ZERO, B.ZERO]
    for k, axis in enumerate(axes_):
        lam = B.ZERO
        for m in range(len(axes_)):
            lam = B.add(lam, B.mul(inverse[k][m], delta[m]))
        move = [B.add(move[c], B.mul(axis.g[c], lam)) for c in range(2)]
    value = local.moved(e, N.Construct("vec2", tuple(move)))
    return weight, value


def cell_sampled(e: N.Expr, site_axes, kernel: str, mean: list[float] | None = None) -> N.Expr:
    """``e`` (a float site of one or two axes, ``site_axes`` = ((X, offset), ...)) by the cell
    rule (module docstring); ``mean``: its mean beyond the window, measured if None (the
    window's own mass is spread over it where no mean can be measured)."""
    if not T.is_float(e.ty):
        raise ValueError(f"the cell rule averages float values, not {e.ty}")
    n = len(site_axes)
    if n not in (1, 2):
        raise ValueError(f"the cell rule takes one or two axes, not {n}")
    mean = measured_mean(e) if mean is None else mean
    axes_ = [_Axis(x, offset, kernel) for x, offset in site_axes]
    inverse = _inverse([[a.covariance(b) for b in axes_] for a in axes_])
    windows = [a.window() for a in axes_]
    points = _points(n)

    # the first point (in the pixel's own cell) outside the loop: it is also the value at a
    # zero footprint; the others in a loop that stays a loop, so the site is printed once
    cell, signs, share = points[0]
    w0, first = _point(e, axes_, inverse, [windows[k][cell[k]] for k in range(n)],
                       [B.f(float(q)) for q in signs], B.f(share))
    rest = points[1:]
    owner = ("cells", n, kernel, local.digest(e))
    i, acc = N.LoopVar(owner, 0, "float"), N.LoopVar(owner, 1, e.ty)
    step = B.add(i, B.f(1.0))

    def table(values) -> N.Expr:  # at iteration i, the value of point rest[i]
        return local.table(values, i)

    chosen = []
    for k in range(n):
        o = table([p[0][k] for p in rest])
        entry = list(windows[k][WINDOW])
        for off in range(WINDOW - 1, -WINDOW - 1, -1):
            below = B.cmp("lt", o, B.f(off + 0.5))
            entry = [B.select(below, a, b) for a, b in zip(windows[k][off], entry)]
        chosen.append(entry)
    weight, value = _point(e, axes_, inverse, chosen, [table([p[1][k] for p in rest])
                                                       for k in range(n)],
                           table([p[2] for p in rest]))
    term = B.select(B.cmp("gt", weight, B.ZERO), B.mul(B.broadcast(weight, e.ty), value),
                    B.broadcast(B.ZERO, e.ty))
    loop = loops.close(owner, [B.f(0.0), B.broadcast(B.ZERO, e.ty)], [step, B.add(acc, term)],
                       N.Const(False, "bool"), len(rest))
    total = B.add(B.mul(B.broadcast(w0, e.ty), first), N.LoopOut(loop, 1, e.ty))
    mass = _window_mass(windows)
    if mean is not None and len(mean) == T.size(e.ty):
        beyond = _constant(mean, e.ty)
        tail = B.call("max", B.sub(B.ONE, mass), B.ZERO)
        total = B.add(total, B.mul(B.broadcast(tail, e.ty), beyond))
    else:  # the window's mean beyond it
        total = B.div(total, B.broadcast(B.call("max", mass, B.f(1e-12)), e.ty))
    s, t = B.sigma()
    sharp = B.cmp("le", B.call("max", s, t), B.f(0.0))
    return B.select(sharp, first, total)


def _window_mass(windows) -> N.Expr:
    """The kernel's mass on the window: the product of the per-axis sums."""
    mass = B.ONE
    for w in windows:
        axis_mass = B.ZERO
        for entry in w.values():
            axis_mass = B.add(axis_mass, entry[0])
        mass = B.mul(mass, axis_mass)
    return mass


def _constant(values: list[float], ty: str) -> N.Expr:
    return B.f(values[0]) if ty == "float" else N.Construct(ty, tuple(B.f(v) for v in values))


#: the window's mass below which the faded rule is its mean alone (its points are not
#: evaluated: the far field of a view costs next to nothing)
FAR_MASS = 1e-3


def faded(root: N.Expr, k: int, kernel: str, fade: float | N.Expr = 1.0) -> N.Expr | None:
    """The local sampling rule at k points with the cell rule's far field: the k points'
    mean weighted by the kernel's mass on the window of three cells of the shader's lattices
    (the largest of its sites' masses, so the coarsest lattice decides), the rest at the
    shader's measured mean:

        f̂ = M · (1/k) Σᵢ f(uv + L zᵢ) + (1 − M) · mean(f)

    Where the footprint covers many cells, k points are k samples of a pattern whose average
    is its mean; the mean is the better estimate of what lies beyond the window.  ``fade``
    scales the footprint M is taken under (the points keep the pixel's own): at 2 the mean
    takes over where the footprint is half as wide, which suits a pattern whose cells average
    out sooner (the search picks it by measurement, docs/method.md §4.6).  M is 1 at a zero
    footprint, where this is the shader itself.  None where the shader draws no lattice or its
    mean cannot be measured.  ``fade`` may be a float of the program (a kernel parameter), which
    then must be positive where it runs."""
    if not isinstance(fade, N.Expr) and not (fade > 0.0 and math.isfinite(fade)):
        raise ValueError(f"the fade scale must be a positive number, not {fade!r}")
    found = sites(root)
    mean = measured_mean(root) if found else None
    if mean is None or len(mean) != T.size(root.ty):
        return None
    mass: N.Expr | None = None
    for _, site_axes in found:
        m = _window_mass([_Axis(x, offset, kernel).window() for x, offset in site_axes])
        mass = m if mass is None else B.call("max", mass, m)
    assert mass is not None, "a measured mean: found is not empty"
    if isinstance(fade, N.Expr):  # M under the footprint fade²·Σ: every footprint read scaled
        mass = local.scaled(mass, fade)
    elif fade != 1.0:
        mass = local.residual(mass, 1.0 - fade * fade)
    far = _constant(mean, root.ty)
    near = B.add(B.mul(B.broadcast(mass, root.ty), local.sampled(root, k, kernel)),
                 B.mul(B.broadcast(B.sub(B.ONE, mass), root.ty), far))
    # the points only where their weight shows: below FAR_MASS the mean alone is within
    # FAR_MASS times the pattern's range of the rule
    return B.lazy(B.cmp("gt", mass, B.f(FAR_MASS)), near, far)


def cell_shader(root: N.Expr, kernel: str) -> N.Expr | None:
    """``root`` with each of its sites (:func:`sites`) under the cell rule; None where it has
    none."""
    found = sites(root)
    if not found:
        return None
    return Substitute({id(d): cell_sampled(d, a, kernel) for d, a in found})(root)
