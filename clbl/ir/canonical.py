"""Canonical forms: equivalent spellings of a shader brought to one IR before band-limiting.

A small rule system over the elaborated IR (docs/canonical.md).  Every rule keeps what the
shader computes, exactly or up to float rounding (never on a set of pixels that has area:
``sign`` and ``mod`` stay calls, because their exact values on constant pieces matter, and
their normal form is the piecewise algebra of clbl.bandlimit.forms):

- vectors are scalarized (componentwise calls, ops and selects become one scalar node per
  component; swizzles pick components), so every later pass sees scalars;
- ``x − floor(x)`` (and ``x − (floor(x) + c)``) is ``fract(x)`` (``− c``), as GLSL defines
  fract; ``mix(a, b, t)`` with constant ends is ``a + (b − a)·t``: both keep dataflow widths
  from depending on the spelling (a sum adds its terms' widths);
- identities: ``x ± 0``, ``x·1``, ``x / 1`` are x; negation: ``-1·x``, ``0 − x`` and ``x·−1`` are
  ``−x``; ``−(−x)`` is x; ``a + (−b)`` is
  ``a − b`` and ``a − (−b)`` is ``a + b`` (exact in IEEE arithmetic);
- comparisons are a sign test of a difference, ``g > 0`` or ``g ≥ 0`` (``a < b`` and
  ``b > a`` are ``b − a > 0``); the difference is not re-associated or scaled (that would
  move exact zeros of integer-valued differences): a scaled or shifted comparison of one atom
  (``2·fract(s) < 1`` and ``0.5 > fract(s)``) reaches one function in the piecewise algebra;
- conditions: ``!c``, ``&&``, ``||`` and ``==``/``!=`` of bools in a select become nested
  selects on single comparisons; ``float(c)`` and ``step(e, x)`` are selects of 1 and 0;
  arithmetic with a constant moves into a select of constants (``1 − step(a, b)``); a select
  of constants has its larger value first;
- comparisons of min/max are conditions on their arguments (``min(a, b) < c`` is
  ``a < c || b < c``), of ``abs(x)`` with a constant two comparisons of x, of ``sqrt(x)``
  (x ≥ 0 by its structure) with a constant c ≥ 0 a comparison of x with c²;
- ``pow(x, n)`` for n = 0..4 is a product (``x·x`` keeps the site: a square candidate),
  ``pow(x, 0.5)`` is ``sqrt(x)``; ``max(x, −x)`` is ``abs(x)``, ``min(x, −x)`` is
  ``−abs(x)``, ``sqrt(x·x)`` is ``abs(x)``; ``clamp(x, 0, 1)`` is ``saturate(x)``, and of a
  sign, ``saturate(sign(x))``, the select ``x > 0 ? 1 : 0`` (equal at x = 0 too);
  ``sign(a·b)`` is ``sign(a)·sign(b)`` and ``a·b > 0`` compares that product of signs;
- ``dot(a, b)`` is Σ a_i·b_i, ``distance(a, b)`` is ``length(a − b)``, ``sqrt(x² + y²)`` is
  ``length(vec2(x, y))``, and a comparison ``length(v) op c`` is ``dot(v, v) op c²``;
- int arithmetic on ``int(x)`` of floats and int constants is computed in float where it is
  converted or compared (``int(x)`` is ``trunc(x)``, C's ``a % c`` is ``a − c·trunc(a/c)``,
  ``a % c == 0`` is ``mod(a, c) == 0``), exact for values below 2^24;
- structurally equal nodes are one node.

Candidate sites survive every rule (a rewritten node keeps the site of the node it came from),
so ``clbl check`` still points at the user's source.
"""

from __future__ import annotations

import dataclasses

from clbl import builtins as bi
from clbl.ir import nodes as N
from clbl.ir.make import make_call
from clbl.ir.mapper import IdentityMapper, Mapper, walk
from clbl.ir import loops
from clbl.ir.normal_forms import (ONE, REWRITTEN, ZERO, Keys, call, components, lift, op,
                                  select, vector)
from clbl.lang import types as T

__all__ = ["REWRITTEN", "Keys", "canonicalize", "intern", "node_count"]


class Canonicalize(Mapper):
    """Elaborated IR → canonical, scalarized IR (the module docstring; rules in clbl.ir.normal_forms)."""

    def __init__(self):
        super().__init__()
        self.keys = Keys()

    def map_Const(self, e):
        return e

    map_Input = map_Param = map_Uniform = map_Const

    def map_Swizzle(self, e):
        parts = components(self(e.base))
        return vector(e.ty, [parts[i] for i in e.indices])

    def map_Construct(self, e):
        args = [self(a) for a in e.args]
        if not T.is_vector(e.ty):
            (arg,) = args
            if arg.ty == "bool" and e.ty == "float":
                return select(arg, ONE, ZERO, self.keys)
            if arg.ty == "int" and e.ty == "float":
                lifted = lift(arg, self.keys)
                if lifted is not None:
                    return lifted
            return dataclasses.replace(e, args=(arg,)) if arg is not e.args[0] else e
        parts = [c for a in args for c in components(a)]
        n = T.size(e.ty)
        return vector(e.ty, parts * n if len(parts) == 1 else parts[:n])

    def map_Op(self, e):
        args = [components(self(a)) for a in e.args]
        n = T.size(e.ty)
        scalar_ty = "float" if T.is_float(e.ty) else e.ty
        return vector(e.ty, [op(e.op, tuple(a[i % len(a)] for a in args), scalar_ty, e.site,
                                self.keys) for i in range(n)])

    def map_Call(self, e):
        b = bi.BUILTINS[e.fn]
        args = [self(a) for a in e.args]
        if b.geometric or b.vector_args:  # a vector argument as its components, one form
            args = [vector(a.ty, components(a)) if T.is_vector(a.ty) else a for a in args]
        if e.fn in ("distance", "dot"):
            return self._geometric(e.fn, args)
        if e.fn == "length" and T.size(args[0].ty) == 1:
            return call("abs", (args[0],), "float", None, self.keys)  # length(x) = |x|
        if b.geometric or b.vector_args:
            return make_call(e.fn, tuple(args), e.ty, e.site) if e.ty in ("float", "int") \
                else N.Call(e.fn, tuple(args), e.ty, e.site)
        parts = [components(a) for a in args]
        n = T.size(e.ty)
        scalar_ty = "float" if T.is_float(e.ty) else e.ty
        return vector(e.ty, [call(e.fn, tuple(p[i % len(p)] for p in parts), scalar_ty, e.site,
                                  self.keys) for i in range(n)])

    def _geometric(self, fn: str, args) -> N.Expr:
        """dot(a, b) = Σ a_i·b_i and distance(a, b) = length(a − b), as GLSL defines them (the
        OpenCL and GLSL lowerings compute the same); length stays a call (its dataflow width
        averages its components', which suits distances), but for comparisons."""
        if fn == "distance":
            x, y = (components(a) for a in args)
            diff = vector(args[0].ty, [op("sub", (p, q), "float", None, self.keys)
                                       for p, q in zip(x, y)])
            return call("abs", (diff,), "float", None, self.keys) if T.size(diff.ty) == 1 \
                else N.Call("length", (diff,), "float")
        total = None
        for p, q in zip(components(args[0]), components(args[1])):
            term = op("mul", (p, q), "float", None, self.keys)
            total = term if total is None else op("add", (total, term), "float", None, self.keys)
        assert total is not None, "a dot product of vectors without components"
        return total

    def map_Select(self, e):
        cond = self(e.cond)
        a, b = components(self(e.then)), components(self(e.otherwise))
        return vector(e.ty, [select(cond, x, y, self.keys) for x, y in zip(a, b)])

    def map_LoopVar(self, e):
        return e

    def map_Loop(self, e):
        """Its arguments, and its body as a DAG of its own (clbl.ir.loops)."""
        body = Canonicalize()
        body.keys = self.keys
        roots = [body(x) for x in loops.body_roots(e)]
        return dataclasses.replace(e, args=tuple(self(a) for a in e.args), next=tuple(roots[:-1]),
                                   stop=roots[-1])

    def map_LoopOut(self, e):
        return dataclasses.replace(e, loop=self(e.loop))

    def map_BLCall(self, e):
        raise TypeError("canonical forms come before band-limiting")

    def map_Piecewise(self, e):
        raise TypeError("canonical forms come before recognition")


class Intern(IdentityMapper):
    """Structurally equal nodes become one object (shared, so codegen computes them once)."""

    def __init__(self):
        super().__init__()
        self.table: dict = {}

    def _dispatch(self, expr):
        result = super()._dispatch(expr)
        unique = self.table.setdefault(result, result)
        self._memo[id(expr)] = unique
        return unique


def intern(root: N.Expr) -> N.Expr:
    return Intern()(root)


def canonicalize(root: N.Expr) -> N.Expr:
    """The canonical IR of an elaborated shader (module docstring)."""
    return intern(Canonicalize()(root))


def node_count(root: N.Expr) -> int:
    return len(walk(root))
