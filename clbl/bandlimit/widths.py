"""Width models: how wide the footprint of a replaced node's argument is.

Each model maps (site, argument g) to an IR expression w with g's shape,
in terms of the pixel footprint ``sigma`` = (σ_s, σ_t):

- :class:`Dataflow`, the paper's static rule: sums add widths, products and
  quotients by uv-independent values scale them, other operations average the
  non-zero widths of their inputs;
- :class:`Linear`, w = |c0 + c1·σ_s + c2·σ_t| per replaced node and component,
  with the coefficients as kernel arguments (``params``) so that fitting them
  never recompiles;
- :class:`clbl.bandlimit.moments.Moments`, w = √Var g with a mean and a variance carried
  through every node (docs/moments.md);
- :class:`Gradient`, w = sqrt((∂g/∂s·σ_s)² + (∂g/∂t·σ_t)²) by forward-mode
  differentiation (:mod:`clbl.bandlimit.derivatives`).  Piecewise-constant
  primitives (floor, step, sign...) contribute a zero derivative: their jumps
  are what band-limiting smooths, not a stretch of the footprint.

Widths are always computed on the *original* shader's expressions.
"""

from __future__ import annotations

from enum import StrEnum

from clbl.bandlimit.derivatives import Derivative
from clbl.bandlimit.primitives import FLT_MAX, TINY_W
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.make import make_op
from clbl.ir.mapper import Mapper
from clbl.lang import types as T


class Dataflow(Mapper):
    """The paper's width propagation; ``B.ZERO`` marks a statically zero width."""

    def width(self, site: int, arg: N.Expr) -> N.Expr:
        return self(arg)

    def map_Const(self, e):
        return B.ZERO

    def map_Param(self, e):
        return B.ZERO

    map_Uniform = map_Param

    def map_Input(self, e):
        return N.Input("sigma", "vec2") if e.name == "uv" else B.ZERO

    def _average(self, widths, ty):
        mean = B.mean(widths)
        if B.is_zero(mean):
            return B.ZERO
        if T.size(mean.ty) > T.size(ty):  # reductions (dot, length): mean of components
            parts = [B.component(mean, i) for i in range(T.size(mean.ty))]
            return self._average(parts, ty)
        return mean

    def map_Op(self, e):
        if e.ty in ("bool", "int", "uint") or e.op == "bits":  # (a float of an int's bits)
            return B.ZERO
        w = [self(a) for a in e.args]
        if e.op in ("add", "sub"):
            return B.add(*w)
        if e.op == "neg":
            return w[0]
        a, b = e.args
        if e.op == "mul" and B.is_zero(w[0]):
            return B.mul(B.call("abs", a), w[1])
        if e.op in ("mul", "div") and B.is_zero(w[1]):
            scaled = B.call("abs", b)
            return B.mul(scaled, w[0]) if e.op == "mul" else B.div(w[0], scaled)
        if e.op == "mul":  # |a|·w_b + |b|·w_a: scales as the product does (x ↦ cx: x² by c²)
            return B.add(B.mul(B.call("abs", a), w[1]), B.mul(B.call("abs", b), w[0]))
        return self._average(w, e.ty)

    def map_Call(self, e):
        return self._average([self(a) for a in e.args], e.ty)

    map_BLCall = map_Call

    def map_Piecewise(self, e):
        return self(e.body)

    def map_Select(self, e):
        return self._average([self(e.then), self(e.otherwise)], e.ty)

    def map_Loop(self, e):
        return [self(a) for a in e.args]

    def map_LoopOut(self, e):
        """A loop that stays a loop is one more operation: the mean of its inputs' widths."""
        return loop_spread(self(e.loop), e.ty)

    def map_Swizzle(self, e):
        w = self(e.base)
        if B.is_zero(w) or T.size(w.ty) == 1:  # a scalar width is every component's
            return w if len(e.indices) == 1 or B.is_zero(w) else N.Construct(e.ty, (w,))
        return B.component(w, e.indices[0]) if len(e.indices) == 1 else N.Swizzle(
            w, e.indices, e.ty)

    def map_Construct(self, e):
        parts = [self(a) for a in e.args]
        if all(map(B.is_zero, parts)) or not T.is_vector(e.ty):
            return parts[0] if not T.is_vector(e.ty) and T.is_float(e.ty) else B.ZERO
        parts = [B.broadcast(p, a.ty) if T.is_float(a.ty) else B.broadcast(B.ZERO, a.ty)
                 for p, a in zip(parts, e.args)]
        return N.Construct(e.ty, tuple(parts))


def loop_spread(spreads: list[N.Expr], ty: str) -> N.Expr:
    """The spread (a width, a variance) of a value a loop that stays a loop computes: the mean
    of the non-zero spreads of what it reads (each its components' mean), as for any other
    operation whose spread is not followed through it; zero for an int or a bool."""
    if not T.is_float(ty):
        return B.ZERO
    scalars = []
    for w in spreads:
        if not B.is_zero(w):
            scalars.append(B.mean([B.component(w, i) for i in range(T.size(w.ty))]))
    mean = B.mean(scalars)
    return mean if B.is_zero(mean) or T.size(ty) == 1 else N.Construct(ty, (mean,))


def vanishing(w: N.Expr) -> N.Expr:
    """A width model's width made faithful (docs/method.md §4): 0 where the footprint is (a
    derivative's 0·∞, or a second moment's rounding, is no blur), and 0 where it is not a
    number (an infinite derivative at a kink: the rules' max(w, ·) would turn a NaN into an
    arbitrary width)."""
    if B.is_zero(w):
        return w
    ss, st = B.sigma()
    sharp = make_op("and", (B.cmp("le", ss, B.f(TINY_W)), B.cmp("le", st, B.f(TINY_W))), "bool")
    zero = B.broadcast(B.ZERO, w.ty)
    parts = []
    for i in range(T.size(w.ty)):
        c = B.component(w, i)
        parts.append(B.select(B.cmp("le", B.call("abs", c), B.f(FLT_MAX)), c, B.ZERO))
    finite = parts[0] if len(parts) == 1 else N.Construct(w.ty, tuple(parts))
    return B.select(sharp, zero, finite)


class Gradient:
    """w = sqrt(∇gᵀ Σ ∇g) = sqrt((∂g/∂s σ_s)² + 2 ∂g/∂s ∂g/∂t Σ_st + (∂g/∂t σ_t)²),
    componentwise: the standard deviation of g's linearization over the whole footprint
    covariance Σ (its cross term Σ_st is 0 where the footprint's axes are s and t, and carries
    a rotated or sheared view's ellipse), exact for a linear form a·s + b·t."""

    def __init__(self):
        self.derivative = Derivative()

    def width(self, site: int, arg: N.Expr) -> N.Expr:
        ds, dt = self.derivative(arg)
        ss, st = B.sigma()
        terms = [B.mul(B.mul(d, d), B.mul(s, s)) for d, s in ((ds, ss), (dt, st))
                 if not B.is_zero(d)]
        if not terms:
            return B.ZERO
        if len(terms) == 2:
            terms.append(B.mul(B.mul(B.f(2.0), B.mul(ds, dt)), B.sigma_st()))
        total = terms[0]
        for t in terms[1:]:
            total = B.add(total, t)
        if len(terms) > 1:  # (rounding can take a thin ellipse's variance below 0)
            total = B.call("max", total, B.broadcast(B.ZERO, total.ty))
        return vanishing(B.call("sqrt", total))


class Linear:
    """w = |c0 + c1·σ_s + c2·σ_t + Σ_j c_{3+j}·m_j(g)| per component of every *copy* of a site
    (an unrolled loop repeats a source site on other arguments, such as the octaves of an fBm,
    and each copy gets its own width), with m_j the widths of the ``scaled`` models (instances
    of :data:`SCALED`'s models, in that order): the search picks per node which terms it fits,
    the dataflow model's affine terms or one model's scale (docs/moments.md).

    The coefficients are kernel arguments (``params``, from ``offset``), so that fitting them
    never recompiles, or with ``values`` constants that fold: a zero coefficient drops its term,
    so a node the search gave dataflow widths computes no moments.  ``layout`` fixes where each
    (site, argument) lives (:func:`clbl.bandlimit.transform.linear_layout`); without one, slots
    are handed out in the order widths are asked for."""

    def __init__(self, offset: int = 0, layout: dict | None = None, scaled=(), values=None):
        self.layout, self.scaled, self.values = layout, tuple(scaled), values
        self.stride = 3 + len(self.scaled)  # coefficients per component
        self.slots: dict[tuple, int] = {} if layout is None else dict(layout)
        self.offset = offset  # first params index used (the search keeps node masks before)
        self.count = 0 if layout is None else sum(
            self.stride * T.size(arg.ty) for _, arg in layout)

    def _coefficient(self, index: int) -> N.Expr:
        if self.values is None:
            return N.Param(self.offset + index)
        return B.f(float(self.values[index]))

    def width(self, site: int, arg: N.Expr) -> N.Expr:
        n, k = T.size(arg.ty), self.stride
        key = (site, arg)
        if key not in self.slots:
            if self.layout is not None:
                raise KeyError(f"site {site} has no width slot for this argument")
            self.slots[key] = self.count
            self.count += k * n
        base = self.slots[key]
        ss, st = B.sigma()
        parts = []
        for i in range(n):
            c0, c1, c2 = (self._coefficient(base + k * i + j) for j in range(3))
            w = B.add(c0, B.add(B.mul(c1, ss), B.mul(c2, st)))
            for j, model in enumerate(self.scaled):
                c = self._coefficient(base + k * i + 3 + j)
                if not B.is_zero(c):
                    w = B.add(w, B.mul(c, B.component(model.width(site, arg), i)))
            parts.append(B.call("abs", w))
        return parts[0] if n == 1 else N.Construct(arg.ty, tuple(parts))


class Width(StrEnum):
    """How a replaced node's filter width is found (docs/method.md §4), or the per-node choice
    that is not a width (``local``: the node's subprogram averaged over its footprint at
    clbl.bandlimit.local.SEARCH_SAMPLES points, docs/method.md §4.5).  A str whose value is its
    name in the CLI, the YAML and metrics.json; :meth:`parse` reads one at the edge."""

    DATAFLOW = "dataflow"
    GRADIENT = "gradient"
    MOMENTS = "moments"
    LINEAR = "linear"  # the search's: dataflow's terms with fitted coefficients
    LOCAL = "local"

    @classmethod
    def parse(cls, name: str, among: tuple[Width, ...] | None = None) -> Width:
        known = among or tuple(cls)
        if name not in known:
            raise ValueError(f"unknown width model {name!r}; known: "
                             f"{', '.join(w.value for w in known)}")
        return cls(name)


#: the width models a user may name (``linear`` is the search's, with fitted coefficients)
CHOICES = (Width.DATAFLOW, Width.GRADIENT, Width.MOMENTS)
#: the models whose width the search's Linear widths may scale, in their term order (c3, c4...)
SCALED = (Width.MOMENTS, Width.GRADIENT)
LOCAL = Width.LOCAL
#: what a search may give a replaced node (``search.widths``): a width model, or the local rule
SEARCHABLE = (Width.DATAFLOW, *SCALED, LOCAL)
#: the width model of a band-limiting without a search (clbl bandlimit, clbl demo, the API)
DEFAULT_WIDTHS = Width.DATAFLOW
#: what a search gives them unless told (``clbl search --widths``, the YAML's search.widths):
#: the paper's dataflow widths.  ``dataflow,gradient`` does better on patterns of rotated or
#: bent coordinates, because gradient widths keep the footprint's cross term (docs/method.md
#: §2). On the styles corpus at the quick search (bench/styles.py, 256²): rotated stripes
#: 0.67x -> 0.35x the 16-spp error, wavy stripes 0.81x -> 0.29x, warped rings 0.36x -> 0.13x,
#: SDF shapes 0.38x -> 0.15x, wood 1.22x -> 0.54x. It is not the default because a second
#: model takes the space from 2^n genomes to 3^n: the quick budget's genetic search covers less
#: of it, and equivalent spellings of one shader then searched 8% apart (the metamorphic
#: corpus's brick, whose HLSL spelling has other candidates), past the 5% they must agree within.
DEFAULT_SEARCH = (Width.DATAFLOW,)
