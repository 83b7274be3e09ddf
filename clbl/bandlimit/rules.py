"""The rule table: how each candidate node is replaced by its band-limited form.

One entry per candidate builtin (plus ``sq``, the square x*x), keyed by the
builtin declarations.  A rule has two small pure parts:

- ``argument(args)``: the expression g whose footprint width the rule needs
  (the width model measures it on the *original* shader);
- ``apply(args, w, options)``: the band-limited replacement built from the
  (already transformed) arguments, the width w of g, and the kernel named in
  ``options`` — never a module global.

``mix`` has no rule and is not a candidate: it is linear in its ends, and its
interpolant is band-limited through its own nodes (docs/method.md section 3).

The primitives themselves (``abs_gauss``, ``fract_box``, ...) live in
:mod:`clbl.bandlimit.primitives` (numpy) and :mod:`clbl.library.primitives` (every device).
"""

from __future__ import annotations

import functools

from dataclasses import dataclass
from typing import Callable

from clbl.bandlimit.noise import NOISE_PRIMITIVES
from clbl.bandlimit.primitives import PRIMITIVES
from clbl.library.spec import Filter, primitive_name
from clbl.ir import build as B
from clbl.ir import nodes as N


@dataclass(frozen=True)
class Options:
    kernel: str  # the pixel filter: no default here (the one default is DEFAULT_KERNEL's)

    def __post_init__(self):
        object.__setattr__(self, "kernel", Filter.parse(self.kernel))  # (parsed once, here)


@dataclass(frozen=True)
class Rule:
    argument: Callable[[tuple], N.Expr]
    apply: Callable[[tuple, N.Expr, Options], N.Expr]
    doc: str


def prim(fn: str, x: N.Expr, w: N.Expr, options: Options, *extra) -> N.Expr:
    """The band-limited primitive ``fn`` for the options' kernel, componentwise."""
    name = primitive_name(fn, options.kernel)
    if name not in PRIMITIVES:
        raise KeyError(f"no band-limited primitive {name!r}")
    return N.BLCall(name, (x, B.broadcast(w, x.ty), *extra), x.ty)


def first(args):
    return args[0]


RULES: dict[str, Rule] = {}


def rule(name: str, argument=first):
    """Register ``fn(args, w, options)`` as the rule of builtin ``name``."""

    def register(fn):
        RULES[name] = Rule(argument, fn, (fn.__doc__ or "").strip())
        return fn

    return register


def _is_const(e) -> bool:
    return isinstance(e, N.Const)


def _direct(fn: str, a, w, o):
    return prim(fn, a[0], w, o)


#: the builtins whose rule is the band-limited primitive of the same name, and what it computes
DIRECT = {
    "abs": "|x| ↦ abs_K(x, w)",
    "sign": "sign x ↦ sign_K(x, w)  (Gaussian: erf(x / w√2))",
    "fract": "fract x ↦ fract_K(x, w)",
    "sin": "sin x ↦ sin x · ĝ(1)  (Gaussian: e^(−w²/2))",
    "cos": "cos x ↦ cos x · ĝ(1)",
    "exp": "exp x ↦ exp x · M(1), the kernel's moment generating function (Gaussian e^(w²/2))",
}
for _fn, _doc in DIRECT.items():
    RULES[_fn] = Rule(first, functools.partial(_direct, _fn), _doc)


@rule("floor")
def _floor(a, w, o):
    """floor x = x − fract x ↦ x − fract_K(x, w)  (linearity)"""
    return B.sub(a[0], prim("fract", a[0], w, o))


@rule("ceil")
def _ceil(a, w, o):
    """ceil x = floor x + 1 almost everywhere ↦ x − fract_K(x, w) + 1"""
    return B.add(_floor(a, w, o), B.ONE)


@rule("trunc")
def _trunc(a, w, o):
    """trunc x = floor x − H(x) + 1 (H the unit step) ↦ floor_K − step0_K + 1"""
    return B.add(B.sub(_floor(a, w, o), prim("step0", a[0], w, o)), B.ONE)


@rule("round", argument=lambda a: B.add(a[0], B.f(0.5)))
def _round(a, w, o):
    """round x = floor(x + ½) but on the halfway points ↦ x + ½ − fract_K(x + ½, w)"""
    return _floor([B.add(a[0], B.f(0.5))], w, o)


@rule("mod", argument=lambda a: B.div(a[0], a[1]))
def _mod(a, w, o):
    """mod(x, c) = c·fract(x / c) ↦ c·fract_K(x / c, w_{x/c})  (exact for constant c)"""
    return B.mul(a[1], prim("fract", B.div(a[0], a[1]), w, o))


@rule("min", argument=lambda a: B.sub(a[0], a[1]))
def _min(a, w, o):
    """min(a, b) = (a + b − |a − b|) / 2 ↦ (a + b − abs_K(a − b, w)) / 2"""
    s = B.add(a[0], a[1])
    return B.mul(B.sub(s, prim("abs", B.sub(a[0], a[1]), w, o)), B.f(0.5))


@rule("max", argument=lambda a: B.sub(a[0], a[1]))
def _max(a, w, o):
    """max(a, b) = (a + b + |a − b|) / 2 ↦ (a + b + abs_K(a − b, w)) / 2"""
    s = B.add(a[0], a[1])
    return B.mul(B.add(s, prim("abs", B.sub(a[0], a[1]), w, o)), B.f(0.5))


@rule("saturate")
def _saturate(a, w, o):
    """clamp(x, 0, 1) ↦ sat_K(x, w)"""
    return prim("sat", a[0], w, o)


@rule("clamp")
def _clamp(a, w, o):
    """clamp(x, lo, hi) = lo + (hi − lo)·sat((x − lo)/(hi − lo)) ↦ sat_K with w/(hi − lo);
    non-constant bounds: min(max(x, lo), hi) through the abs rule twice"""
    x, lo, hi = a
    if _is_const(lo) and _is_const(hi) and hi.value > lo.value:
        span = B.sub(hi, lo)
        t = B.div(B.sub(x, lo), span)
        return B.add(lo, B.mul(span, prim("sat", t, B.div(w, span), o)))
    return _min((_max((x, lo), w, o), hi), w, o)


@rule("step", argument=lambda a: B.sub(a[1], a[0]))
def _step(a, w, o):
    """step(e, x) = H(x − e) ↦ step0_K(x − e, w)  (a step of one atom, such as a step of a
    fract, is a piecewise subprogram instead, band-limited exactly: bandlimit/recognize.py)"""
    e, x = a
    return prim("step0", B.sub(x, e), w, o)


@rule("smoothstep", argument=lambda a: B.div(B.sub(a[2], a[0]), B.sub(a[1], a[0])))
def _smoothstep(a, w, o):
    """smoothstep(e0, e1, x) = s((x − e0)/(e1 − e0)), s(t) = 3t² − 2t³ on [0, 1]
    ↦ smooth_K(t, w_t)"""
    e0, e1, x = a
    return prim("smooth", B.div(B.sub(x, e0), B.sub(e1, e0)), w, o)


@rule("sq")
def _sq(a, w, o):
    """x·x ↦ x² + w² (every variance-matched kernel)"""
    return prim("pown", a[0], w, o, N.Const(2, "int"))


def noise_prim(fn: str, args: tuple, w: N.Expr, options: Options) -> N.Expr:
    """The band-limited noise ``fn`` on (p, w_vec2, scalars...): one scalar call, not componentwise."""
    name = primitive_name(fn, options.kernel)
    if name not in NOISE_PRIMITIVES:
        raise KeyError(f"no band-limited primitive {name!r}")
    p, *rest = args
    return N.BLCall(name, (p, B.broadcast(w, p.ty), *rest), "float")


@rule("pnoise")
def _pnoise(a, w, o):
    """pnoise(p) ↦ Σ_corners g.x ψ̂1 ψ̂0 + g.y ψ̂0 ψ̂1, ψ̂ = ψ ∗ K per axis (exact up to a cap
    per kernel, attenuated beyond it: bandlimit/noise.py)"""
    return noise_prim("pnoise", a, w, o)


@rule("gabor")
def _gabor(a, w, o):
    """gabor(p, F, ω) ↦ Σ of the impulses' Gabor kernels convolved with N(0, diag(w²)), again
    Gabor kernels (exact; box/tent use that Gaussian form, primitives FALLBACKS)"""
    return noise_prim("gabor", a, w, o)
