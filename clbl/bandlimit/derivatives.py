"""Forward-mode differentiation of IR expressions with respect to uv = (s, t).

:class:`Derivative` maps a node to (∂/∂s, ∂/∂t) as IR expressions of the
node's type, ``B.ZERO`` where statically zero.  Only uv varies: the other
scene inputs are treated as locally constant (band-limiting is relative to
uv).  Piecewise-constant builtins (floor, ceil, trunc, sign, step) have a zero
derivative: their jumps are what band-limiting smooths, so they add nothing
to a footprint width.  fract and mod have the derivative of their argument
almost everywhere.  ``DERIVATIVES`` is keyed by the builtin declarations.
"""

from __future__ import annotations

import math

from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.elaborate import make_swizzle
from clbl.ir.mapper import Mapper
from clbl.lang import types as T


def _chain(factor):
    """d f(x) = f'(x)·dx for a one-argument builtin, f' given as factor(x)."""
    return lambda a, d: B.mul(factor(a[0]), d[0]) if not B.is_zero(d[0]) else B.ZERO


def _zero(a, d):
    return B.ZERO


def _dot(a, b):
    terms = [B.mul(B.component(a, i), B.component(b, i)) for i in range(T.size(a.ty))]
    total = terms[0]
    for t in terms[1:]:
        total = B.add(total, t)
    return total


def _d_length(a, d):
    return B.div(_dot(a[0], d[0]), B.call("length", a[0], ty="float"))


def _d_normalize(a, d):
    n = B.call("normalize", a[0])
    return B.div(B.sub(d[0], B.mul(n, _dot(n, d[0]))), B.call("length", a[0], ty="float"))


def _d_cross(a, d):
    terms = [B.call("cross", d[0], a[1]) if not B.is_zero(d[0]) else B.ZERO,
             B.call("cross", a[0], d[1]) if not B.is_zero(d[1]) else B.ZERO]
    return B.add(*terms)


def _d_pow(a, d):
    x, y = a
    base = B.mul(B.mul(y, B.call("pow", x, B.sub(y, B.ONE))), d[0])
    return B.add(base, B.mul(B.mul(B.call("log", x), B.call("pow", x, y)), d[1]))


def _d_atan(a, d):
    if len(a) == 1:
        return B.div(d[0], B.add(B.ONE, B.mul(a[0], a[0])))
    y, x = a
    return B.div(B.sub(B.mul(x, d[0]), B.mul(y, d[1])), B.add(B.mul(x, x), B.mul(y, y)))


def _d_clamp(a, d):
    x, lo, hi = a
    inside = B.select(B.cmp("lt", _scalar(x), _scalar(lo)), d[1], d[0])
    return B.select(B.cmp("gt", _scalar(x), _scalar(hi)), d[2], inside)


def _scalar(e):
    return B.component(e, 0)


def _d_minmax(op):
    def rule(a, d):
        x, y = a
        pick = B.cmp("lt", _scalar(y), _scalar(x)) if op == "min" else B.cmp(
            "lt", _scalar(x), _scalar(y))
        return B.select(pick, d[1], d[0])

    return rule


def _d_smoothstep(a, d):
    e0, e1, x = a
    t = B.call("clamp", B.div(B.sub(x, e0), B.sub(e1, e0)), B.ZERO, B.ONE)
    slope = B.div(B.mul(B.f(6.0), B.mul(t, B.sub(B.ONE, t))), B.sub(e1, e0))
    return B.mul(slope, d[2])


FD_STEP = 1e-3


def _d_noise(fn):
    """Noise: central finite differences in IR, (f(.. + h ..) − f(.. − h ..)) / 2h per argument
    component (h = 1e-3), chained with that component's derivative.  Good enough for a
    footprint width (only its magnitude matters) and far cheaper than mirroring the hash
    lookups in a derivative; the features of both noises are ~0.15 units, ≫ h."""

    def rule(a, d):
        total = None
        for i, (arg, da) in enumerate(zip(a, d)):
            for c in range(T.size(arg.ty)):
                dc = B.component(da, c) if T.size(da.ty) > 1 else da
                if B.is_zero(dc):
                    continue
                shifted = [_shift(arg, c, sign * FD_STEP) for sign in (1.0, -1.0)]
                ends = [B.call(fn, *a[:i], x, *a[i + 1:], ty="float") for x in shifted]
                term = B.mul(B.mul(B.sub(*ends), B.f(0.5 / FD_STEP)), dc)
                total = term if total is None else B.add(total, term)
        return B.ZERO if total is None else total

    return rule


def _shift(e, c, h):
    if T.size(e.ty) == 1:
        return B.add(e, B.f(h))
    step = [B.f(h if j == c else 0.0) for j in range(T.size(e.ty))]
    return B.add(e, N.Construct(e.ty, tuple(step)))


DERIVATIVES = {
    "pnoise": _d_noise("pnoise"), "gabor": _d_noise("gabor"),
    "abs": _chain(lambda x: B.call("sign", x)),
    "sign": _zero, "floor": _zero, "ceil": _zero, "trunc": _zero, "step": _zero,
    "fract": lambda a, d: d[0],
    "mod": lambda a, d: B.sub(d[0], B.mul(B.call("floor", B.div(a[0], a[1])), d[1])),
    "min": _d_minmax("min"), "max": _d_minmax("max"),
    "clamp": _d_clamp,
    "saturate": lambda a, d: B.select(
        B.cmp("and", B.cmp("ge", _scalar(a[0]), B.ZERO), B.cmp("le", _scalar(a[0]), B.ONE)),
        d[0], B.broadcast(B.ZERO, a[0].ty)),
    "mix": lambda a, d: B.add(B.add(B.mul(d[0], B.sub(B.ONE, a[2])), B.mul(d[1], a[2])),
                              B.mul(B.sub(a[1], a[0]), d[2])),
    "smoothstep": _d_smoothstep,
    "sin": _chain(lambda x: B.call("cos", x)),
    "cos": _chain(lambda x: B.neg(B.call("sin", x))),
    "tan": _chain(lambda x: B.div(B.ONE, B.mul(B.call("cos", x), B.call("cos", x)))),
    "asin": _chain(lambda x: B.call("inversesqrt", B.sub(B.ONE, B.mul(x, x)))),
    "acos": _chain(lambda x: B.neg(B.call("inversesqrt", B.sub(B.ONE, B.mul(x, x))))),
    "atan": _d_atan,
    "exp": _chain(lambda x: B.call("exp", x)),
    "exp2": _chain(lambda x: B.mul(B.f(math.log(2)), B.call("exp2", x))),
    "log": _chain(lambda x: B.div(B.ONE, x)),
    "log2": _chain(lambda x: B.div(B.f(1 / math.log(2)), x)),
    "pow": _d_pow,
    "sqrt": _chain(lambda x: B.div(B.f(0.5), B.call("sqrt", x))),
    "inversesqrt": _chain(lambda x: B.mul(B.f(-0.5), B.call("pow", x, B.broadcast(B.f(-1.5),
                                                                                   x.ty)))),
    "radians": _chain(lambda x: B.f(math.pi / 180)),
    "degrees": _chain(lambda x: B.f(180 / math.pi)),
    "length": _d_length,
    "distance": lambda a, d: _d_length((B.sub(a[0], a[1]),), (B.sub(d[0], d[1]),)),
    "dot": lambda a, d: B.add(_dot(d[0], a[1]), _dot(a[0], d[1])),
    "normalize": _d_normalize,
    "cross": _d_cross,
}


class Derivative(Mapper):
    """node → (∂node/∂s, ∂node/∂t)."""

    def map_Const(self, e):
        return B.ZERO, B.ZERO

    map_Param = map_Const

    def map_Input(self, e):
        if e.name != "uv":
            return B.ZERO, B.ZERO
        one, zero = B.ONE, B.ZERO
        return N.Construct("vec2", (one, zero)), N.Construct("vec2", (zero, one))

    def _pairs(self, args):
        pairs = [self(a) for a in args]
        return [p[0] for p in pairs], [p[1] for p in pairs]

    def map_Op(self, e):
        if e.ty in ("bool", "int"):
            return B.ZERO, B.ZERO
        return tuple(self._op(e, d) for d in self._pairs(e.args))

    def _op(self, e, d):
        if e.op == "neg":
            return B.neg(d[0])
        if e.op in ("add", "sub"):
            return B.add(d[0], d[1]) if e.op == "add" else B.sub(d[0], d[1])
        a, b = e.args
        if e.op == "mul":
            return B.add(B.mul(d[0], b), B.mul(a, d[1]))
        return B.div(B.sub(B.mul(d[0], b), B.mul(a, d[1])), B.mul(b, b))  # div

    def map_Call(self, e):
        rule = DERIVATIVES[e.fn]
        return tuple(_zero_or(rule(e.args, d), d) for d in self._pairs(e.args))

    def map_Select(self, e):
        (ts, tt), (os_, ot) = self(e.then), self(e.otherwise)
        return tuple(B.ZERO if B.is_zero(a) and B.is_zero(b) else B.select(
            e.cond, B.broadcast(a, e.ty), B.broadcast(b, e.ty)) for a, b in ((ts, os_), (tt, ot)))

    def map_Piecewise(self, e):
        return self(e.body)

    def map_Swizzle(self, e):
        return tuple(B.ZERO if B.is_zero(d) else make_swizzle(B.broadcast(d, e.base.ty), e.indices)
                     for d in self(e.base))

    def map_Construct(self, e):
        if not T.is_vector(e.ty):
            return self(e.args[0]) if T.is_float(e.ty) and T.is_float(e.args[0].ty) else (
                B.ZERO, B.ZERO)
        out = []
        for d in self._pairs(e.args):
            if all(map(B.is_zero, d)):
                out.append(B.ZERO)
            else:
                parts = [B.broadcast(x, a.ty) for x, a in zip(d, e.args)]
                out.append(N.Construct(e.ty, tuple(parts)))
        return tuple(out)


def _zero_or(value, d):
    return B.ZERO if all(map(B.is_zero, d)) else value
