"""Cell functions: subprograms that read the pixel only through quantizers (docs/piecewise.md,
"Cell functions").

A *quantizer* is ``floor``, ``ceil``, ``trunc``, ``round``, ``roundEven`` or a conversion of a
float to ``int`` or ``uint``.  Its value is constant on unit cells of its argument X (cells
bounded at the integers, or at the half-integers for the roundings), so a subprogram that
depends on the pixel only through quantizers of continuous arguments (*axes*) is a step-wise
function of the axes: a hash of an integer lattice coordinate (cell colours, an integer hash,
a table indexed by a cell), Blender's ``int(abs(floor(x))) % 2`` checker, a parity of an
integer sum.  An axis the shader also reads unquantized (value noise's fract(p) beside
floor(p), a shape drawn inside each cell) makes no cell function: the shader is no step
function of that axis, and a blur of the cells' values alone would be wrong at every cell's
edge.  The forms algebra (clbl.bandlimit.forms) sees only functions with finitely many values;
these have a value per cell, so they are blurred here by what the footprint covers instead:
with f_k the position of X_k in its cell,

    f̂ = Σ_o Π_k w_k(o_k) · f(cell + o),   w_k(o) = S(f_k − o) − S(f_k − o − 1),

o over the cells at offsets −R..R per axis and S the kernel's blurred step of X_k's width
(``step0``); the mass beyond ±R is spread evenly over the 2R + 1 cells, so the weights sum to
1 and a footprint far wider than the window tends to the window's mean (the mean of 25 cells
of a hash, 13/25 of a checker's colour) rather than to its outermost cells.
f(cell + o) is the subprogram with each axis replaced by the centre of the neighbouring cell:
every quantizer of that axis then computes its neighbour's value.  Exact for the separable
kernel where the axes are independent coordinates (floor(s), floor(t)) and the kernel spans
at most R cells; an approximation where axes are correlated.  R is as large as
:data:`MAX_EVALUATIONS` copies of the subprogram allow (1 axis: 3, 2 axes: 2, 3 axes: 1).
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass
from typing import cast

import numpy as np

from clbl.bandlimit import forms as F
from clbl.bandlimit import piecewise as pw
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.ir.mapper import (IdentityMapper, depending, input_names, reachable, walk,
                            with_children)
from clbl.scene.inputs import PER_PIXEL

#: quantizing builtins and where their cells are bounded (integers + offset)
QUANTIZERS = {"floor": 0.0, "ceil": 0.0, "trunc": 0.0, "round": 0.5, "roundEven": 0.5}
MAX_EVALUATIONS = 27  # copies of a subprogram one blur may make
MAX_RADIUS = 3
_CONFLICT = "conflict"  # an axis quantized on two lattices (floor(x) beside round(x))


@dataclass(frozen=True)
class CellForm:
    """The blur of a cell function (the ``form`` of its :class:`clbl.ir.nodes.Piecewise`):
    per axis (its atoms, in order) the offset of its cells' bounds, and the radius."""

    offsets: tuple[float, ...]
    radius: int


def radius_for(axes: int) -> int:
    """The most cells per side that (2R + 1)^axes ≤ MAX_EVALUATIONS allows."""
    r = int((MAX_EVALUATIONS ** (1.0 / axes) - 1.0) / 2.0 + 1e-9)
    return min(r, MAX_RADIUS)


def quantized(e: N.Expr) -> tuple[N.Expr, float] | None:
    """(X, offset) when ``e`` is a quantizer of the scalar float X."""
    if isinstance(e, N.Call) and e.fn in QUANTIZERS and len(e.args) == 1:
        x = e.args[0]
        return (x, QUANTIZERS[e.fn]) if x.ty == "float" else None
    if (isinstance(e, N.Construct) and e.ty in ("int", "uint") and len(e.args) == 1
            and e.args[0].ty == "float"):
        return e.args[0], 0.0
    return None


class Analysis:
    """Per node of the IR (outside recognized subprograms' bodies): its axes (a dict axis id →
    offset; None where the node reads the pixel continuously) and whether it is a non-linear
    function of its cells (something to blur beyond a quantizer itself)."""

    def __init__(self, root: N.Expr):
        varies = depending(root, lambda e: isinstance(e, N.Input) and e.name in PER_PIXEL)
        self.axes: dict[int, dict | None] = {}
        self.nonlinear: dict[int, bool] = {}
        # axes the shader also reads otherwise than quantized (value noise's fract(p) beside
        # floor(p)): a function of their cells is not the shader's step function there
        self.continuous: set[int] = set()
        for e in walk(root):
            if id(e) not in varies:
                self.axes[id(e)], self.nonlinear[id(e)] = {}, False
            else:
                self.axes[id(e)], self.nonlinear[id(e)] = self._of(e)
            q = quantized(e)
            kids = (e.body,) if isinstance(e, N.Piecewise) else e.children()  # (atoms: in it)
            self.continuous.update(id(c) for c in kids if q is None or c is not q[0])

    def _of(self, e: N.Expr):
        q = quantized(e)
        if q is not None:
            x, offset = q
            inner = self.axes[id(x)]
            if inner is None:  # a continuous argument: a new axis
                return {id(x): offset}, False
            # a quantizer of cells: the same cells (int(floor(x))), a step of them else
            return inner, self.nonlinear[id(x)] or quantized(x) is None
        if isinstance(e, N.Input):
            return None, False
        kids = (e.body,) if isinstance(e, N.Piecewise) else e.children()
        axes: dict = {}
        for c in kids:
            a = self.axes[id(c)]
            if a is None:
                return None, False
            for k, offset in a.items():
                axes[k] = offset if axes.get(k, offset) == offset else _CONFLICT
        if isinstance(e, N.Piecewise):
            return axes, True  # a recognized subprogram: already a step of its own
        return axes, self._nonlinear(e, kids)

    def _nonlinear(self, e: N.Expr, kids) -> bool:
        if isinstance(e, N.Op) and e.op in ("add", "sub", "neg"):
            return any(self.nonlinear[id(c)] for c in kids)
        if isinstance(e, N.Op) and e.op in ("mul", "div"):
            constant = [not self.axes[id(c)] for c in kids]
            if any(constant):  # scaled by a value of the frame
                return any(self.nonlinear[id(c)] for c in kids)
            return True
        if isinstance(e, (N.Construct, N.Swizzle)):
            return any(self.nonlinear[id(c)] for c in kids)
        return True

    def cover(self, e: N.Expr) -> bool:
        """A scalar function of a few axes, each on one lattice."""
        axes = self.axes.get(id(e)) or {}  # (None: read continuously, no axes)
        return (e.ty in ("float", "int", "uint", "bool") and bool(axes)
                and _CONFLICT not in axes.values() and radius_for(len(axes)) >= 1
                and not any(a in self.continuous for a in axes))

    def candidate(self, e: N.Expr) -> bool:
        """A float cover that is a non-linear function of its cells (not a recognized
        subprogram: that one's blur is exact)."""
        return (e.ty == "float" and self.nonlinear[id(e)] and self.cover(e)
                and not isinstance(e, N.Piecewise))


def _outside(root: N.Expr) -> list[N.Expr]:
    """Every node reachable from ``root`` without entering a recognized subprogram's body."""
    return reachable(root, lambda e: e.atoms if isinstance(e, N.Piecewise) else e.children())


def maximal(root: N.Expr, info: Analysis) -> list[N.Expr]:
    """The candidates that no enclosing candidate covers: the output, or under a node that is
    no scalar function of clean cells (a vector, a continuous one), through nodes that are
    none of the candidates (a comparison deciding a candidate select is covered by it)."""
    outside = {id(n) for n in _outside(root)}
    nodes = [n for n in reversed(walk(root)) if id(n) in outside]  # parents first
    exposed = {id(root)}
    for p in nodes:
        if not info.cover(p) or (not info.candidate(p) and id(p) in exposed):
            exposed.update(id(c) for c in (p.atoms if isinstance(p, N.Piecewise)
                                            else p.children()))
    return [e for e in reversed(nodes) if id(e) in exposed and info.candidate(e)]


def axis_nodes(e: N.Expr, info: Analysis) -> tuple[tuple[N.Expr, float], ...]:
    """A candidate's axes in a stable order (first met walking its body)."""
    axes = info.axes[id(e)]
    assert axes is not None, "a candidate is a cover: it has axes"
    return tuple((n, axes[id(n)]) for n in walk(e) if id(n) in axes)


class Substitute(IdentityMapper):
    """The DAG with some nodes (by identity) replaced."""

    def __init__(self, table: dict[int, N.Expr]):
        super().__init__()
        self.table = table

    def _dispatch(self, expr):
        if id(expr) in self.table:
            result = self.table[id(expr)]
            self._memo[id(expr)] = result
            self._keep.append(expr)
            return result
        return super()._dispatch(expr)


def emit(e: N.Piecewise, axes, widths, step) -> N.Expr:
    """The blur of the cell function ``e`` (its form a :class:`CellForm`): ``axes`` its atoms
    as the band-limited shader computes them, ``widths`` theirs, ``step(g, w)`` the kernel's
    blurred step."""
    form = cast(CellForm, e.form)
    r = form.radius
    per_axis = []
    for x, w, offset in zip(axes, widths, form.offsets):
        shifted = B.sub(x, B.f(offset))
        base = B.call("floor", shifted)
        f = B.sub(shifted, base)
        # S(f − o): the mass at or beyond the lower bound of cell o, for o = −R..R + 1
        s = {o: step(B.sub(f, B.f(float(o))), w) for o in range(-r, r + 2)}
        spread = B.mul(B.sub(B.ONE, B.sub(s[-r], s[r + 1])), B.f(1.0 / (2 * r + 1)))
        weights = [B.add(B.sub(s[o], s[o + 1]), spread) for o in range(-r, r + 1)]
        centres = [B.add(base, B.f(offset + 0.5 + o)) for o in range(-r, r + 1)]
        per_axis.append(list(zip(weights, centres)))
    total: N.Expr | None = None
    for choice in itertools.product(*per_axis):
        table = {id(a): centre for a, (_, centre) in zip(e.atoms, choice)}
        value = Substitute(table)(e.body)
        weight = functools.reduce(B.mul, [w for w, _ in choice])
        term = B.mul(weight, value)
        total = term if total is None else B.add(total, term)
    assert total is not None, "product() yields one choice at least"
    return total


def is_cells(e: N.Expr) -> bool:
    return isinstance(e, N.Piecewise) and isinstance(e.form, CellForm)


def recognize_cells(root: N.Expr, first_site: int):
    """``root`` with its maximal cell functions wrapped (after the forms' recognition, whose
    subprograms are left as they are); also new site → (the candidate sites inside it, a span
    to show it at where it has none, or None: int() conversions alone carry no span, and its
    kind: "cells", or "piecewise" for a periodic one, :func:`periodic_form`)."""
    info = Analysis(root)
    chosen = {id(e): e for e in maximal(root, info)}
    if not chosen:
        return root, {}
    outer: dict[int, N.Expr] = {}
    shown: dict[int, tuple] = {}
    site = first_site
    for e in walk(root):
        rebuilt = with_children(e, [outer[id(c)] for c in e.children()])
        outer[id(e)] = rebuilt
        if id(e) in chosen:
            body = walk(e)
            sites = tuple(sorted({n.site for n in body if getattr(n, "site", None) is not None}))
            span = next((n.span for n in body if getattr(n, "span", None) is not None), None)
            axes = axis_nodes(e, info)
            form = periodic_form(rebuilt, [(outer[id(a)], o) for a, o in axes]) or CellForm(
                tuple(offset for _, offset in axes), radius_for(len(axes)))
            outer[id(e)] = N.Piecewise(rebuilt, tuple(outer[id(a)] for a, _ in axes), form,
                                       "float", site)
            shown[site] = (sites, span, "cells" if isinstance(form, CellForm) else "piecewise")
            site += 1
    return outer[id(root)], shown


#: the longest period, in cells per axis, a cell function is looked for as periodic with, and
#: the cells per axis the period is checked on (centred on the origin)
MAX_PERIOD, PERIOD_WINDOW = 4, 24


def periodic_form(body: N.Expr, axes) -> F.Form | None:
    """A cell function of one or two axes that repeats every p ≤ MAX_PERIOD cells on each
    (Blender's ``int(abs(floor(x))) % 2`` checker, ``(i ^ j) & 1``, a parity of an integer sum)
    as the piecewise-constant periodic function it is: Σ f(a, b) · [cell ≡ a mod p]·[cell ≡ b
    mod q] over one period (docs/piecewise.md, "Cell functions").  Its blur is then the forms'
    exact periodic one, with the footprint's cross term (clbl.bandlimit.cross), whatever
    integers spell it, rather than the window of cells.  The period is checked on the
    PERIOD_WINDOW cells per axis around the origin, with the function evaluated by numpy at each
    cell's centre; None where it does not repeat there, reads another input than its axes or
    a uniform (which an engine can change, and the period with it), or has more than two
    axes."""
    if not 1 <= len(axes) <= 2:
        return None
    names = [f"clbl_cell_axis{k}" for k in range(len(axes))]
    table: dict[int, N.Expr] = {id(a): N.Input(name, "float")
                                for (a, _), name in zip(axes, names)}
    probe = Substitute(table)(body)
    if input_names(probe) - set(names) or any(isinstance(e, N.Uniform) for e in walk(probe)):
        return None
    half = PERIOD_WINDOW // 2
    cells = np.arange(-half, half, dtype=np.float64)
    grid = np.meshgrid(*([cells] * len(axes)), indexing="ij")
    values = {name: (g.ravel() + offset + 0.5).astype(np.float32)
              for name, g, (_, offset) in zip(names, grid, axes)}
    try:
        with np.errstate(all="ignore"):
            f = np.asarray(evaluate_ir(probe, values), np.float64).reshape(grid[0].shape)
    except (ValueError, ArithmeticError):
        return None
    if not np.all(np.isfinite(f)):
        return None
    periods = []
    for k in range(len(axes)):
        found = next((p for p in range(1, MAX_PERIOD + 1)
                      if np.array_equal(np.roll(f, -p, axis=k)[_inner(f.ndim, k, p)],
                                        f[_inner(f.ndim, k, p)])), None)
        if found is None:
            return None
        periods.append(found)
    form = F.constant(0.0)
    origin = tuple(half for _ in axes)  # (the cell 0 of each axis in f's indices)
    for residues in itertools.product(*(range(p) for p in periods)):
        value = float(f[tuple(o + r for o, r in zip(origin, residues))])
        if value == 0.0:
            continue
        term = F.constant(value)
        for k, (r, p, (_, offset)) in enumerate(zip(residues, periods, axes)):
            term = F.mul(term, F.of_atom(k, _residue(r, p, offset)))
        form = F.add(form, term)
    return form


def _inner(ndim: int, axis: int, p: int) -> tuple:
    """The cells whose p-th neighbour along ``axis`` is inside the window (np.roll wraps)."""
    return tuple(slice(0, -p) if k == axis else slice(None) for k in range(ndim))


def _residue(r: int, p: int, offset: float) -> pw.Uni:
    """[floor(X − offset) ≡ r mod p] as a periodic function of X (period p)."""
    cuts = sorted({(k + offset) % p for k in range(p)} | {0.0})
    edges = cuts + [float(p)]
    segs = [pw.Seg(lo, hi, lo, (1.0 if math.floor((lo + hi) / 2 - offset) % p == r else 0.0,))
            for lo, hi in zip(edges[:-1], edges[1:]) if hi > lo]
    return pw.normalize(pw.const_pieces(0.0), pw.from_segs(segs, float(p)))
