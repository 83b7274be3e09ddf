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
from clbl.builtins import BUILTINS
from clbl.ir import build as B
from clbl.ir import loops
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
    return B.select(sharp, B.broadcast(B.ZERO, w.ty), finite(w))


class Gradient:
    """w = sqrt(∇gᵀ Σ ∇g) = sqrt((∂g/∂s σ_s)² + 2 ∂g/∂s ∂g/∂t Σ_st + (∂g/∂t σ_t)²),
    componentwise: the standard deviation of g's linearization over the whole footprint
    covariance Σ (its cross term Σ_st is 0 where the footprint's axes are s and t, and carries
    a rotated or sheared view's ellipse), exact for a linear form a·s + b·t."""

    def __init__(self):
        self.derivative = Derivative()

    def width(self, site: int, arg: N.Expr) -> N.Expr:
        variance, terms = _quadratic_form(*self.derivative(arg))
        return _spread(variance, signed=terms > 1)


def _quadratic_form(ds: N.Expr, dt: N.Expr) -> tuple[N.Expr, int]:
    """(∇ᵀ Σ ∇ = ds² σ_s² + dt² σ_t² + 2 ds dt Σ_st for the gradient (ds, dt), componentwise;
    its count of terms): B.ZERO and 0 where the gradient is."""
    ss, st = B.sigma()
    terms = [B.mul(B.mul(d, d), B.mul(s, s)) for d, s in ((ds, ss), (dt, st)) if not B.is_zero(d)]
    if len(terms) == 2:
        terms.append(B.mul(B.mul(B.f(2.0), B.mul(ds, dt)), B.sigma_st()))
    return _sum(terms), len(terms)


def _spread(variance: N.Expr, signed: bool) -> N.Expr:
    """The width √variance made faithful (:func:`vanishing`); with ``signed``, a sum whose
    rounding can go below 0 (a thin ellipse's cross term) is clamped first."""
    if B.is_zero(variance):
        return B.ZERO
    if signed:
        variance = B.call("max", variance, B.broadcast(B.ZERO, variance.ty))
    return vanishing(B.call("sqrt", variance))


def _sum(terms: list[N.Expr]) -> N.Expr:
    live = [t for t in terms if not B.is_zero(t)]
    if not live:
        return B.ZERO
    total = live[0]
    for t in live[1:]:
        total = B.add(total, t)
    return total


class Curvature:
    """The second-order rule (docs/method.md §4.7): each argument a of a replaced node taken at
    its mean over the footprint, E a(uv + X) ≈ a + ½ tr(H_a Σ) (:meth:`shift`), and the width of
    the primitive's argument g the standard deviation of g's quadratic model,
    w = sqrt(∇gᵀ Σ ∇g + ½ tr((H_g Σ)²)), with ∇ and H from forward-mode differentiation of the
    program itself (clbl.bandlimit.derivatives, applied twice).  Both are exact for a quadratic
    g under the Gaussian (the mean under every kernel); the primitive's closed form at that mean
    and width is then the second-order Taylor expansion of E f(g(X)) where the footprint is
    small, f(g) + ½ f''(g) ∇gᵀΣ∇g + ½ f'(g) tr(H_g Σ), and stays the kernel's bounded blur where
    it is not (a sine fades to 0 instead of the expansion's 1 − w²/2 turning negative).

    A subprogram that calls a noise (whose derivative is a finite difference) keeps only its
    gradient: a difference of differences would cost four noise calls per component and
    direction for a second derivative whose size is mostly the difference's rounding."""

    def __init__(self):
        self.derivative = Derivative()
        self._second = _Frozen()
        self._hessians: dict[int, tuple] = {}
        # the sites band-limited by their own rules: a replaced node inside g is already at
        # its own mean, so its curvature is not counted again.  None: every candidate; a set of
        # sites; or site -> params index of the switch that replaces it (the search's one
        # kernel).  BandLimit sets it before any width is asked.
        self.replaced: set[int] | dict[int, int] | None = None

    def _parts(self, g: N.Expr) -> tuple:
        """(∂g/∂s, ∂g/∂t, H, H of the mean): the Hessians as (H_ss, H_st, H_tt), each
        B.ZERO where statically zero, faded by :meth:`_trust`; the mean's leaves out the
        curvature of the replaced nodes inside g (:meth:`_freeze`)."""
        key = id(g)
        if key not in self._hessians:
            ds, dt = self.derivative(g)
            zero = (B.ZERO,) * 3
            full = mean = zero
            if not _calls_numeric(g):
                self._freeze(g)
                full, mean = (self._hessian(d, ds, dt) for d in (self.derivative, self._second))
                trust = self._trust(g) if full != zero else None
                if trust is not None:
                    full, mean = (tuple(B.mul(h, trust) for h in hs) for hs in (full, mean))
            self._hessians[key] = (g, (ds, dt, full, mean))  # (g kept: its id stays its own)
        return self._hessians[key][1]

    @staticmethod
    def _hessian(derivative, ds: N.Expr, dt: N.Expr) -> tuple:
        hss, hst = derivative(ds) if not B.is_zero(ds) else (B.ZERO, B.ZERO)
        htt = derivative(dt)[1] if not B.is_zero(dt) else B.ZERO
        return hss, hst, htt

    def _freeze(self, g: N.Expr) -> None:
        """Hold the gradient of each replaced node inside g constant in the second derivative:
        H_g then leaves out ∂g/∂c · H_c for those nodes c, whose band-limited forms are their
        own means over the footprint already (a replaced square x·x is x² + w², and adding
        x's curvature to the sine of it would count the footprint's variance twice)."""
        for n in loops.walk_all(g):
            site = getattr(n, "site", None)
            if site is None or (self.replaced is not None and site not in self.replaced):
                continue
            # behind a switch, the node's curvature counts where the switch leaves it alone
            kept = (B.select(B.cmp("gt", N.Param(self.replaced[site]), B.f(0.5)), B.ZERO, B.ONE)
                    if isinstance(self.replaced, dict) else None)
            for d in self.derivative(n):
                if not B.is_zero(d):
                    self._second.frozen[id(d)] = kept

    def _trust(self, g: N.Expr) -> N.Expr | None:
        """How far g's quadratic model holds over the footprint, from 1 down to 0.  The
        model is g's Taylor expansion at the pixel centre, which holds while the argument h
        of each non-polynomial builtin in g moves over the footprint by less than that
        builtin's scale (its ``curvature`` in clbl.builtins): a unit for a sine, an exp or a
        fract (which resets at the integers of h while its derivative passes through
        unchanged: a tiling of discs, r² = fract(10s)² + ..., has curvature 200 in a cell
        but values in [0, ½] over many), h's own size for a log, a sqrt, a length or a
        divisor.  With w_h² = ∇hᵀΣ∇h the variance of h's linearization over the footprint
        (summed over a vector's components), the trust is 1 / (1 + Σ_h (w_h / (TRUST_SCALE ·
        scale_h))²) over the distinct such nodes: the second-order terms where the footprint
        is well inside every scale, the gradient model's width where it spans one.  None where
        g has no such node (a polynomial's model holds at every footprint)."""
        ratios = []
        for n in loops.walk_all(g):
            moved = _moved_argument(n)
            if moved is None:
                continue
            h, relative = moved
            ds, dt = self.derivative(h)
            var = _components_sum(_quadratic_form(ds, dt)[0])
            if B.is_zero(var):
                continue
            scale = B.f(TRUST_SCALE ** 2)
            if relative:
                scale = B.add(B.mul(scale, _components_sum(B.mul(h, h))), B.f(1e-30))
            ratios.append(B.div(var, scale))
        if not ratios:
            return None
        return B.div(B.ONE, B.add(B.ONE, _sum(ratios)))

    def shift(self, site: int, g: N.Expr, a: N.Expr) -> N.Expr:
        """½ tr(H_a Σ) = ½ (H_ss σ_s² + 2 H_st Σ_st + H_tt σ_t²): how far a's mean over the
        footprint is from its value at the pixel centre (B.ZERO for a linear a)."""
        if not T.is_float(a.ty):
            return B.ZERO
        hss, hst, htt = self._parts(a)[3]
        ss, st = B.sigma()
        half = _sum([B.mul(hss, B.mul(ss, ss)), B.mul(B.f(2.0), B.mul(hst, B.sigma_st())),
                     B.mul(htt, B.mul(st, st))])
        return B.ZERO if B.is_zero(half) else finite(B.mul(half, B.f(0.5)))

    def width(self, site: int, arg: N.Expr) -> N.Expr:
        ds, dt, (hss, hst, htt), _ = self._parts(arg)
        ss, st = B.sigma()
        p, q, r = B.mul(ss, ss), B.mul(st, st), B.sigma_st()
        linear, terms = _quadratic_form(ds, dt)
        # M = H Σ; tr(M²) = M00² + 2 M01 M10 + M11²
        m00, m11 = _sum([B.mul(hss, p), B.mul(hst, r)]), _sum([B.mul(hst, r), B.mul(htt, q)])
        m01, m10 = _sum([B.mul(hss, r), B.mul(hst, q)]), _sum([B.mul(hst, p), B.mul(htt, r)])
        quadratic = _sum([B.mul(m00, m00), B.mul(B.f(2.0), B.mul(m01, m10)), B.mul(m11, m11)])
        # (M01 M10 is signed, as the linear part's cross term is)
        return _spread(_sum([linear, B.mul(quadratic, B.f(0.5))]),
                       signed=terms > 1 or not B.is_zero(quadratic))


class _Frozen(Derivative):
    """A derivative that takes the nodes of ``frozen`` (id -> None) as constants, or scales
    their derivative by a weight (id -> an IR expression)."""

    def __init__(self):
        super().__init__()
        self.frozen: dict[int, N.Expr | None] = {}

    def _dispatch(self, expr):
        if id(expr) not in self.frozen:
            return super()._dispatch(expr)
        weight = self.frozen[id(expr)]
        if weight is None:
            result: tuple = (B.ZERO, B.ZERO)
        else:
            result = tuple(B.mul(d, weight) for d in super()._dispatch(expr))
        self._memo[id(expr)] = result
        self._keep.append(expr)
        return result


#: the footprint spread, in units of a builtin's scale, at which the curvature model keeps half
#: of its second-order terms (Curvature._trust)
TRUST_SCALE = 0.1


def _moved_argument(n: N.Expr) -> tuple[N.Expr, bool] | None:
    """(h, relative) for a node whose Taylor expansion holds over a scale of its argument h:
    a builtin declared with a ``curvature`` (h the argument it is periodic or smooth in: a/b
    for mod, the normalized (x − e0)/(e1 − e0) for smoothstep, a − b for distance) or a
    division (h the divisor, relative); None for any other node."""
    if isinstance(n, N.Op) and n.op == "div" and T.is_float(n.ty):
        return n.args[1], True
    if not (isinstance(n, N.Call) and n.fn in BUILTINS and BUILTINS[n.fn].curvature):
        return None
    a = n.args
    if n.fn == "mod":
        h = B.div(a[0], a[1])
    elif n.fn == "smoothstep":
        h = B.div(B.sub(a[2], a[0]), B.sub(a[1], a[0]))
    elif n.fn == "distance":
        h = B.sub(a[0], a[1])
    else:
        h = a[0]
    return h, BUILTINS[n.fn].curvature == "relative"


def _components_sum(e: N.Expr) -> N.Expr:
    if B.is_zero(e) or T.size(e.ty) == 1:
        return e
    return _sum([B.component(e, i) for i in range(T.size(e.ty))])


def _calls_numeric(g: N.Expr) -> bool:
    """Whether ``g`` calls a builtin whose derivative is a finite difference (the noises)."""
    return any(isinstance(n, N.Call) and n.fn in BUILTINS and BUILTINS[n.fn].d == "numeric"
               for n in loops.walk_all(g))


def finite(e: N.Expr) -> N.Expr:
    """``e`` where each component is finite, else 0 (a shift or a width of an infinite
    derivative, at a kink, moves nothing)."""
    parts = []
    for i in range(T.size(e.ty)):
        c = B.component(e, i)
        parts.append(B.select(B.cmp("le", B.call("abs", c), B.f(FLT_MAX)), c, B.ZERO))
    return parts[0] if len(parts) == 1 else N.Construct(e.ty, tuple(parts))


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

    def shift(self, site: int, g: N.Expr, a: N.Expr) -> N.Expr:
        """How far the argument ``a`` of the node whose width argument is ``g`` moves to its
        mean: Σ_j c_j² · m_j's shift of ``a`` over the scaled models that move arguments (the
        curvature model's ½ tr(H_a Σ)), c_j the term's coefficient in g's first component: a
        width scaled by c is the model's at a footprint scaled by c, whose Σ, and so whose
        shift, scales by c².  B.ZERO where no model moves it (a zero coefficient folds)."""
        if (site, g) not in self.slots:
            self.width(site, g)  # (hands out g's slots, as the width would)
        base = self.slots[(site, g)]
        terms = []
        for j, model in enumerate(self.scaled):
            if not hasattr(model, "shift"):
                continue
            c = self._coefficient(base + 3 + j)
            moved = model.shift(site, g, a)
            if not B.is_zero(c) and not B.is_zero(moved):
                terms.append(B.mul(B.mul(c, c), moved))
        return _sum(terms)


class Width(StrEnum):
    """How a replaced node's filter width is found (docs/method.md §4), or the per-node choice
    that is not a width (``local``: the node's subprogram averaged over its footprint at
    clbl.bandlimit.local.SEARCH_SAMPLES points, docs/method.md §4.5).  A str whose value is its
    name in the CLI, the YAML and metrics.json; :meth:`parse` reads one at the edge."""

    DATAFLOW = "dataflow"
    GRADIENT = "gradient"
    CURVATURE = "curvature"  # the second-order rule: gradient and Hessian (§4.7)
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
CHOICES = (Width.DATAFLOW, Width.GRADIENT, Width.CURVATURE, Width.MOMENTS)
#: the models whose width the search's Linear widths may scale, in their term order (c3, c4...)
SCALED = (Width.MOMENTS, Width.GRADIENT, Width.CURVATURE)
LOCAL = Width.LOCAL
#: what a search may give a replaced node (``search.widths``): a width model, or the local rule
SEARCHABLE = (Width.DATAFLOW, *SCALED, LOCAL)
#: the width model of a band-limiting without a search (clbl bandlimit, clbl demo, the API)
DEFAULT_WIDTHS = Width.DATAFLOW
#: what a search gives them unless told (``clbl search --widths``, the YAML's search.widths):
#: the paper's dataflow widths or gradient widths, which keep the footprint's cross term on
#: patterns of rotated or bent coordinates (docs/method.md §2), one of the two for the whole
#: shader (DEFAULT_MODEL_CHOICE).  On the styles corpus at the quick search (bench/styles.py,
#: 256²), against dataflow alone: rotated stripes 0.67x -> 0.35x the 16-spp error, wavy
#: stripes 0.81x -> 0.29x, warped rings 0.36x -> 0.13x, SDF shapes 0.38x -> 0.15x, the sine
#: plasma 1.38x -> 0.74x, the Truchet 1.16x -> 1.02x, no shader worse (docs/moments.md).
DEFAULT_SEARCH = (Width.DATAFLOW, Width.GRADIENT)
#: how the search gives replaced nodes their width models (``search.width_choice``): each node
#: its own (model genes per node), or one for the whole shader (one gene: 1 + k(2^n − 1)
#: genomes instead of (k + 1)^n, enumerated where k·2^n fits the budget).  The default is per
#: shader: per node, the quick budget's genetic search covers less of (k + 1)^n, and equivalent
#: spellings of one shader then searched up to 8% apart (the metamorphic corpus's brick), past
#: the 5% they must agree within; per shader, every idiom's spellings but noise2's agree.
MODEL_CHOICES = ("node", "shader")
DEFAULT_MODEL_CHOICE = "shader"


def check_choice(widths, choice: str) -> None:
    """Raise ValueError where ``choice`` (of MODEL_CHOICES) cannot give models to ``widths``:
    the local sampling rule is a choice per node."""
    if choice not in MODEL_CHOICES:
        raise ValueError(f"the width model is chosen per {' or per '.join(MODEL_CHOICES)}, "
                         f"not per {choice!r}")
    if choice == "shader" and LOCAL in widths:
        raise ValueError(f"'{LOCAL}' (the local sampling rule) is chosen per node: with it "
                         "among the widths, width_choice must be 'node'")
