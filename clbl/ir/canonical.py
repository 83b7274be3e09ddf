"""Canonical forms: equivalent spellings of a shader brought to one IR before band-limiting.

A small rule system over the elaborated IR (docs/canonical.md).  Every rule keeps what the
shader computes, exactly or up to float rounding (never on a set of pixels that has area:
``sign`` and ``mod`` stay calls, because their exact values on constant pieces matter, and
their normal form is the piecewise algebra of clbl.bandlimit.forms):

- vectors are scalarized (componentwise calls, ops and selects become one scalar node per
  component; swizzles pick components), so every later pass sees scalars;
- negation: ``-1·x``, ``0 − x`` and ``x·−1`` are ``−x``; ``−(−x)`` is x; ``a + (−b)`` is
  ``a − b`` and ``a − (−b)`` is ``a + b`` (exact in IEEE arithmetic);
- comparisons are a sign test of a difference in a linear normal form, ``g > 0`` or
  ``g ≥ 0`` (``a < b`` is ``b − a > 0``; terms in a fixed order, scaled so the first has
  coefficient ±1: ``2·fract(s) < 1`` and ``0.5 > fract(s)`` are the same test);
- conditions: ``!c``, ``&&``, ``||`` and ``==``/``!=`` of bools in a select become nested
  selects on single comparisons; ``float(c)`` and ``step(e, x)`` are selects of 1 and 0;
  arithmetic with a constant moves into a select of constants (``1 − step(a, b)``); a select
  of constants has its larger value first;
- ``pow(x, n)`` for n = 0..4 is a product (``x·x`` keeps the site: a square candidate),
  ``pow(x, 0.5)`` is ``sqrt(x)``; ``max(x, −x)`` is ``abs(x)``, ``min(x, −x)`` is
  ``−abs(x)``; ``clamp(x, 0, 1)`` is ``saturate(x)``;
- structurally equal nodes are one node.

Candidate sites survive every rule (a rewritten node keeps the site of the node it came from),
so ``clbl check`` still points at the user's source.
"""

from __future__ import annotations

import dataclasses
import hashlib

from clbl import builtins as bi
from clbl.ir import nodes as N
from clbl.ir.elaborate import const, make_call, make_op, make_select, make_swizzle
from clbl.ir.mapper import IdentityMapper, Mapper, walk
from clbl.lang import types as T

ONE, ZERO = const(1.0, "float"), const(0.0, "float")
#: Builtins no canonical IR calls (always rewritten: step(e, x) is a select of 1 and 0).
REWRITTEN = frozenset({"step"})
COMPARE = {"lt": ("gt", True), "le": ("ge", True), "gt": ("gt", False), "ge": ("ge", False)}


def _fconst(e) -> bool:
    return isinstance(e, N.Const) and e.ty == "float"


class Keys(Mapper):
    """A deterministic structural key per node (a digest; Python's hash is salted per run),
    to order the terms of a normal form the same way in every run."""

    def __init__(self):
        super().__init__()
        self.selects: dict = {}  # canonical selects built so far (see select)

    def _key(self, e, *parts):
        text = "|".join([type(e).__name__, *map(str, parts), *(self(c) for c in e.children())])
        return hashlib.blake2b(text.encode(), digest_size=8).hexdigest()

    def map_Const(self, e):
        return self._key(e, e.ty, repr(e.value))

    def map_Input(self, e):
        return self._key(e, e.name, e.ty)

    def map_Param(self, e):
        return self._key(e, e.index)

    def map_Op(self, e):
        return self._key(e, e.op, e.ty, e.site)

    def map_Call(self, e):
        return self._key(e, e.fn, e.ty, e.site)

    def map_BLCall(self, e):
        return self._key(e, e.prim, e.ty)

    def map_Select(self, e):
        return self._key(e, e.ty)

    def map_Swizzle(self, e):
        return self._key(e, e.indices)

    def map_Construct(self, e):
        return self._key(e, e.ty)

    def map_Piecewise(self, e):
        return self._key(e, e.ty, e.site, repr(e.form))


def components(e: N.Expr) -> list[N.Expr]:
    """The scalar components of a canonical (scalarized) expression."""
    n = T.size(e.ty)
    if n == 1:
        return [e]
    if isinstance(e, N.Construct):
        if len(e.args) == 1:
            return [e.args[0]] * n
        return list(e.args)
    return [make_swizzle(e, (i,)) for i in range(n)]


def vector(ty: str, parts) -> N.Expr:
    parts = tuple(parts)
    return parts[0] if T.size(ty) == 1 else N.Construct(ty, parts)


# ---- scalar rules (each returns the canonical node) -------------------------------------------

def neg(x: N.Expr) -> N.Expr:
    if isinstance(x, N.Op) and x.op == "neg":
        return x.args[0]
    return make_op("neg", (x,), x.ty)


def _linear(e: N.Expr, k: float, terms: dict, order: list, keys: Keys) -> float:
    """Accumulate k·e as Σ coef·atom into ``terms``; returns the constant part."""
    if _fconst(e):
        return k * e.value
    if isinstance(e, N.Op) and e.site is None and e.ty == "float":
        if e.op in ("add", "sub"):
            a = _linear(e.args[0], k, terms, order, keys)
            return a + _linear(e.args[1], k if e.op == "add" else -k, terms, order, keys)
        if e.op == "neg":
            return _linear(e.args[0], -k, terms, order, keys)
        if e.op == "mul" and (_fconst(e.args[0]) or _fconst(e.args[1])):
            c, x = (e.args[0], e.args[1]) if _fconst(e.args[0]) else (e.args[1], e.args[0])
            return _linear(x, k * c.value, terms, order, keys)
        if e.op == "div" and _fconst(e.args[1]) and e.args[1].value != 0:
            return _linear(e.args[0], k / e.args[1].value, terms, order, keys)
    key = keys(e)
    if key not in terms:
        terms[key] = [e, 0.0]
        order.append(key)
    terms[key][1] += k
    return 0.0


def difference(a: N.Expr, b: N.Expr, keys: Keys) -> N.Expr:
    """a − b in linear normal form: terms sorted by key, the first coefficient ±1."""
    terms: dict = {}
    constant = _linear(a, 1.0, terms, [], keys) + _linear(b, -1.0, terms, [], keys)
    live = sorted((k for k, (_, c) in terms.items() if c != 0.0))
    if not live:
        return const(constant, "float")
    scale = 1.0 / abs(terms[live[0]][1])
    out = None
    for k in live:
        atom, c = terms[k]
        c *= scale
        term = atom if c == 1.0 else neg(atom) if c == -1.0 else make_op(
            "mul", (const(c, "float"), atom), "float")
        out = term if out is None else make_op("add", (out, term), "float")
    if constant != 0.0:
        out = make_op("add", (out, const(constant * scale, "float")), "float")
    return out


def compare(op: str, a: N.Expr, b: N.Expr, site, keys: Keys) -> N.Expr:
    """``a op b`` for float scalars as ``g > 0`` or ``g ≥ 0``."""
    strict, swap = COMPARE[op]
    g = difference(b, a, keys) if swap else difference(a, b, keys)
    return make_op(strict, (g, ZERO), "bool", site)


def negate(c: N.Expr, keys: Keys) -> N.Expr | None:
    """The canonical comparison that is true exactly where ``c`` (one) is false, or None."""
    if isinstance(c, N.Op) and c.op in ("gt", "ge") and c.args[1] == ZERO:
        return compare("ge" if c.op == "gt" else "gt", ZERO, c.args[0], c.site, keys)
    return None


def select(cond: N.Expr, a: N.Expr, b: N.Expr, keys: Keys) -> N.Expr:
    """A select on a single comparison (bool logic of conditions becomes nested selects),
    memoized per (cond, a, b) so nested exclusive-ors stay polynomial."""
    memo = keys.selects
    key = (id(cond), id(a), id(b))
    if key not in memo:
        memo[key] = (_select(cond, a, b, keys), cond, a, b)  # keep the operands alive
    return memo[key][0]


def _select(cond: N.Expr, a: N.Expr, b: N.Expr, keys: Keys) -> N.Expr:
    if a.ty == "bool":
        return make_select(cond, a, b)
    if isinstance(cond, N.Op):
        if cond.op == "not":
            return select(cond.args[0], b, a, keys)
        if cond.op == "and":
            return select(cond.args[0], select(cond.args[1], a, b, keys), b, keys)
        if cond.op == "or":
            return select(cond.args[0], a, select(cond.args[1], a, b, keys), keys)
        if cond.op in ("eq", "ne") and cond.args[0].ty == "bool":
            x, y = cond.args
            same, other = (a, b) if cond.op == "eq" else (b, a)
            return select(x, select(y, same, other, keys), select(y, other, same, keys), keys)
    if _fconst(a) and _fconst(b) and a.value < b.value:
        flipped = negate(cond, keys)
        if flipped is not None:
            return make_select(flipped, b, a)
    return make_select(cond, a, b)


def _distribute(op: str, a: N.Expr, b: N.Expr, keys: Keys) -> N.Expr | None:
    """k op select(c, x, y) with constants k, x, y as select(c, k op x, k op y)."""
    for s, k, left in ((b, a, True), (a, b, False)):
        if isinstance(s, N.Select) and _fconst(k) and _fconst(s.then) and _fconst(s.otherwise):
            x, y = ((k, s.then), (k, s.otherwise)) if left else ((s.then, k), (s.otherwise, k))
            return select(s.cond, make_op(op, x, "float"), make_op(op, y, "float"), keys)
    return None


def op(name: str, args: tuple, ty: str, site, keys: Keys) -> N.Expr:
    if name in COMPARE and args[0].ty == "float":
        return compare(name, *args, site, keys)
    if ty != "float":
        return make_op(name, args, ty, site)
    if name == "neg":
        return neg(args[0])
    a, b = args
    if name == "mul" and site is None:
        for x, y in ((a, b), (b, a)):
            if _fconst(x) and x.value == -1.0:
                return neg(y)
    if name == "sub" and _fconst(a) and a.value == 0.0:
        return neg(b)
    if name == "add" and site is None:  # a + (−b) is a − b exactly
        if isinstance(b, N.Op) and b.op == "neg":
            return op("sub", (a, b.args[0]), ty, None, keys)
        if isinstance(a, N.Op) and a.op == "neg":
            return op("sub", (b, a.args[0]), ty, None, keys)
    if name == "sub" and isinstance(b, N.Op) and b.op == "neg":  # a − (−b) is a + b
        return op("add", (a, b.args[0]), ty, None, keys)
    if name in ("add", "sub", "mul", "div"):
        moved = _distribute(name, a, b, keys)
        if moved is not None:
            return moved
    return make_op(name, args, ty, site)


def _is_neg_of(x: N.Expr, y: N.Expr) -> bool:
    return (isinstance(y, N.Op) and y.op == "neg" and y.args[0] == x) or (
        isinstance(x, N.Op) and x.op == "neg" and x.args[0] == y)


def call(fn: str, args: tuple, ty: str, site, keys: Keys) -> N.Expr:
    if ty != "float":
        return make_call(fn, args, ty, site)
    if fn == "step":
        edge, x = args
        return select(compare("ge", x, edge, site, keys), ONE, ZERO, keys)
    if fn == "pow" and _fconst(args[1]):
        x, n = args[0], args[1].value
        if n == 0.5:
            return make_call("sqrt", (x,), ty)
        if n in (0.0, 1.0, 2.0, 3.0, 4.0):
            return _power(x, int(n), site)
    if fn in ("max", "min") and _is_neg_of(*args):
        x = args[0] if not (isinstance(args[0], N.Op) and args[0].op == "neg") else args[1]
        a = make_call("abs", (x,), ty, site)
        return a if fn == "max" else neg(a)
    if fn == "clamp" and args[1] == ZERO and args[2] == ONE:
        return make_call("saturate", (args[0],), ty, site)
    return make_call(fn, args, ty, site)


def _power(x: N.Expr, n: int, site) -> N.Expr:
    if n == 0:
        return ONE
    if n == 1:
        return x
    square = make_op("mul", (x, x), "float", site)
    return {2: square, 3: make_op("mul", (square, x), "float"),
            4: make_op("mul", (square, square), "float")}[n]


# ---- the pass ---------------------------------------------------------------------------------

class Canonicalize(Mapper):
    """Elaborated IR → canonical, scalarized IR (the rules above)."""

    def __init__(self):
        super().__init__()
        self.keys = Keys()

    def map_Const(self, e):
        return e

    map_Input = map_Param = map_Const

    def map_Swizzle(self, e):
        parts = components(self(e.base))
        return vector(e.ty, [parts[i] for i in e.indices])

    def map_Construct(self, e):
        args = [self(a) for a in e.args]
        if not T.is_vector(e.ty):
            (arg,) = args
            if arg.ty == "bool" and e.ty == "float":
                return select(arg, ONE, ZERO, self.keys)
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
        if b.geometric or b.vector_args:
            return make_call(e.fn, tuple(args), e.ty, e.site) if e.ty in ("float", "int") \
                else N.Call(e.fn, tuple(args), e.ty, e.site)
        parts = [components(a) for a in args]
        n = T.size(e.ty)
        scalar_ty = "float" if T.is_float(e.ty) else e.ty
        return vector(e.ty, [call(e.fn, tuple(p[i % len(p)] for p in parts), scalar_ty, e.site,
                                  self.keys) for i in range(n)])

    def map_Select(self, e):
        cond = self(e.cond)
        a, b = components(self(e.then)), components(self(e.otherwise))
        return vector(e.ty, [select(cond, x, y, self.keys) for x, y in zip(a, b)])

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
