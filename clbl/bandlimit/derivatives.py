"""Forward-mode differentiation of IR expressions with respect to uv = (s, t).

:class:`Derivative` maps a node to (∂/∂s, ∂/∂t) as IR expressions of the
node's type, ``B.ZERO`` where statically zero.  Only uv varies: the other
scene inputs are treated as locally constant (band-limiting is relative to
uv).  Piecewise-constant builtins (floor, ceil, trunc, sign, step) have a zero
derivative: their jumps are what band-limiting smooths, so they add nothing
to a footprint width.  fract and mod have the derivative of their argument
almost everywhere.  Each builtin's derivative is declared with it (:mod:`clbl.builtins`,
its ``d`` formula) and compiled here to IR.
"""

from __future__ import annotations

import ast as pyast
from typing import cast

from clbl import builtins as bi
from clbl.ir import build as B
from clbl.ir import loops
from clbl.ir import nodes as N
from clbl.ir.make import make_swizzle
from clbl.ir.mapper import Mapper
from clbl.lang import types as T


def _dot(a, b):
    if B.is_zero(a) or B.is_zero(b):
        return B.ZERO
    terms = [B.mul(B.component(a, i), B.component(b, i)) for i in range(T.size(a.ty))]
    total = terms[0]
    for t in terms[1:]:
        total = B.add(total, t)
    return total


def _scalar(e):
    return B.component(e, 0)


FD_STEP = 1e-3


def _numeric(fn):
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


# ---- the declared formulas (clbl.builtins: a builtin's ``d``) as IR -----------------------------

_NAMES = "abc"
_BIN = {pyast.Add: B.add, pyast.Sub: B.sub, pyast.Mult: B.mul, pyast.Div: B.div}
_CMP = {pyast.Lt: "lt", pyast.LtE: "le", pyast.Gt: "gt", pyast.GtE: "ge"}


class _Formula:
    """A derivative formula compiled once to a function (args, their derivatives) -> IR:
    arithmetic through :mod:`clbl.ir.build` (which folds constants and drops zeros, so the
    derivative of a constant argument costs nothing), calls of builtins, selects on
    comparisons of first components (the IR is scalarized when widths are taken), ``dot``
    expanded to its products and ``cross`` of a zero 0 (both bilinear)."""

    def __init__(self, name: str, text: str):
        self.name, self.text = name, text
        self.tree = pyast.parse(text, mode="eval").body

    def __call__(self, args, ds):
        env = {}
        for i, (a, d) in enumerate(zip(args, ds)):
            env[_NAMES[i]], env["d" + _NAMES[i]] = a, d
        return self._ir(self.tree, env)

    def _ir(self, t, env):
        if isinstance(t, pyast.Constant):  # a formula's constants are numbers
            return B.f(float(cast(float, t.value)))
        if isinstance(t, pyast.Name):
            return env[t.id]
        if isinstance(t, pyast.UnaryOp) and isinstance(t.op, pyast.USub):
            if isinstance(t.operand, pyast.Constant):
                return B.f(-float(cast(float, t.operand.value)))
            return B.neg(self._ir(t.operand, env))
        if isinstance(t, pyast.BinOp):
            return _BIN[type(t.op)](self._ir(t.left, env), self._ir(t.right, env))
        if isinstance(t, pyast.Compare):
            (op,), (right,) = t.ops, t.comparators
            return B.cmp(_CMP[type(op)], _scalar(self._ir(t.left, env)),
                         _scalar(self._ir(right, env)))
        if isinstance(t, pyast.BoolOp):
            conds = [self._ir(v, env) for v in t.values]
            out = conds[0]
            for c in conds[1:]:
                out = B.cmp("and" if isinstance(t.op, pyast.And) else "or", out, c)
            return out
        if isinstance(t, pyast.IfExp):
            then, other = self._ir(t.body, env), self._ir(t.orelse, env)
            if B.is_zero(then) and B.is_zero(other):
                return B.ZERO
            return B.select(self._ir(t.test, env), then, other)
        if isinstance(t, pyast.Call):
            # a formula calls builtins by name
            fn, args = cast(pyast.Name, t.func).id, [self._ir(a, env) for a in t.args]
            if fn == "dot":
                return _dot(*args)
            if fn == "cross" and any(map(B.is_zero, args)):
                return B.ZERO
            widest = max((a.ty for a in args), key=T.size)
            return B.call(fn, *(B.broadcast(a, widest) if isinstance(a, N.Const) else a
                                for a in args))
        raise ValueError(f"{self.name}: derivative {self.text!r}: no {pyast.dump(t)}")


def _rule(b: bi.Builtin):
    if b.d == "numeric":
        return _numeric(b.name)
    formulas = {k: _Formula(b.name, v) for k, v in
                (b.d.items() if isinstance(b.d, dict) else ((n, b.d) for n in b.arities))}
    return lambda args, ds: formulas[len(args)](args, ds)


#: builtin -> (args, one direction's derivatives of them) -> the call's derivative
DERIVATIVES = {name: _rule(b) for name, b in bi.BUILTINS.items()}


class Derivative(Mapper):
    """node → (∂node/∂s, ∂node/∂t)."""

    def map_Const(self, e):
        return B.ZERO, B.ZERO

    map_Param = map_Uniform = map_Const

    def map_Input(self, e):
        if e.name != "uv":
            return B.ZERO, B.ZERO
        one, zero = B.ONE, B.ZERO
        return N.Construct("vec2", (one, zero)), N.Construct("vec2", (zero, one))

    def _pairs(self, args):
        pairs = [self(a) for a in args]
        return [p[0] for p in pairs], [p[1] for p in pairs]

    def map_Op(self, e):
        if e.ty in ("bool", "int", "uint") or e.op == "bits":  # piecewise constant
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

    # A loop that stays a loop (clbl.ir.loops) is differentiated by a loop carrying, beside
    # each value of the original, its two derivatives: value i is value 3i of the derived loop
    # (owner ("d", owner)), its derivatives 3i+1 and 3i+2, and the body's derivatives are
    # taken of the renumbered body, whose LoopVar 3i stands for the value.

    def map_LoopVar(self, e):
        if not T.is_float(e.ty) or not isinstance(e.owner, tuple) or e.index % 3:
            return B.ZERO, B.ZERO
        return tuple(N.LoopVar(e.owner, e.index + k, e.ty) for k in (1, 2))

    def map_Loop(self, e):
        """The derived loop, or None where nothing the loop reads depends on uv."""
        outer = [self(a) for a in e.args]
        if all(B.is_zero(d) for pair in outer for d in pair):
            return None
        owner = ("d", e.owner)
        body = loops.renumber(loops.body_roots(e), e.owner, owner, lambda i: 3 * i)
        inner = Derivative()
        args, nxt = [], []
        for a, pair in zip(e.args, outer):
            args += [a, *(_typed(d, a.ty) for d in pair)]
        for x in body[:-1]:
            nxt += [x, *(_typed(d, x.ty) for d in inner(x))]
        return N.Loop(owner, tuple(args), 3 * e.states, tuple(nxt), body[-1], e.count)

    def map_LoopOut(self, e):
        loop = self(e.loop)
        if loop is None or not T.is_float(e.ty):
            return B.ZERO, B.ZERO
        return tuple(N.LoopOut(loop, 3 * e.index + k, e.ty) for k in (1, 2))

    def map_Swizzle(self, e):
        return tuple(B.ZERO if B.is_zero(d) else make_swizzle(B.broadcast(d, e.base.ty), e.indices)
                     for d in self(e.base))

    def map_Construct(self, e: N.Construct) -> tuple:
        if not T.is_vector(e.ty):
            return self(e.args[0]) if T.is_float(e.ty) and T.is_float(e.args[0].ty) else (
                B.ZERO, B.ZERO)
        out: list[N.Expr] = []
        for d in self._pairs(e.args):
            if all(map(B.is_zero, d)):
                out.append(B.ZERO)
            else:
                parts = [B.broadcast(x, a.ty) for x, a in zip(d, e.args)]
                out.append(N.Construct(e.ty, tuple(parts)))
        return tuple(out)


def _typed(d: N.Expr, ty: str) -> N.Expr:
    """A derivative as a loop's state holds it: of the value's type (a float zero for an int's
    or a bool's, which never changes)."""
    if not T.is_float(ty):
        return B.ZERO
    return B.broadcast(d, ty)


def _zero_or(value, d):
    return B.ZERO if all(map(B.is_zero, d)) else value
