"""The scalar rules of canonical forms (docs/canonical.md), each returning a canonical node.

clbl.ir.canonical walks the elaborated IR and calls these on scalarized children: comparisons
as sign tests of a difference, selects of single comparisons, operator and call identities,
int lifting, sums of squares; and the interval bounds some of them need (a comparison of
``sqrt`` is squared only where the bound is proven non-negative).  ``Keys`` gives every node a
deterministic structural key, which orders the terms of a normal form the same in every run.
"""

from __future__ import annotations

import hashlib
import math
from typing import TypeGuard, cast

import numpy as np

from clbl.ir import nodes as N
from clbl.ir.make import const, make_call, make_op, make_select, make_swizzle
from clbl.ir.mapper import Mapper
from clbl.lang import types as T

ONE, ZERO = const(1.0, "float"), const(0.0, "float")
#: Builtins no canonical IR calls (always rewritten: step(e, x) is a select of 1 and 0;
#: distance(a, b) is length(a − b) and dot(a, b) is Σ a_i·b_i).
REWRITTEN = frozenset({"step", "distance", "dot"})
COMPARE = {"lt": ("gt", True), "le": ("ge", True), "gt": ("gt", False), "ge": ("ge", False)}


def _fconst(e: N.Expr) -> TypeGuard[N.Const]:
    return isinstance(e, N.Const) and e.ty == "float"


class Keys(Mapper):
    """A deterministic structural key per node (a digest; Python's hash is salted per run),
    to order the terms of a normal form the same way in every run."""

    def __init__(self, sites: bool = True):
        super().__init__()
        self.sites = sites  # False: nodes equal but for their site numbers share a key
        self.selects: dict = {}  # canonical selects built so far (see select)
        self.lifted: dict = {}  # id → lift() of an int node (a DAG: each node once)
        self._plain: Keys | None = None
        self.assumed: dict = {}  # (id, known condition, value, depth) → _assume's result
        self.bounds: dict = {}  # id → (bounds(), node), shared by the comparisons

    def plain(self, e: N.Expr) -> str:
        """The key of ``e`` but for site numbers: the same condition written at two places."""
        if not self.sites:
            return self(e)
        if self._plain is None:
            self._plain = Keys(sites=False)
        return self._plain(e)

    def _key(self, e, *parts):
        text = "|".join([type(e).__name__, *map(str, parts), *(self(c) for c in e.children())])
        return hashlib.blake2b(text.encode(), digest_size=8).hexdigest()

    def map_Const(self, e):
        return self._key(e, e.ty, repr(e.value))

    def map_Input(self, e):
        return self._key(e, e.name, e.ty)

    def map_Param(self, e):
        return self._key(e, e.index)

    def map_Uniform(self, e):
        return self._key(e, e.name, e.ty, repr(e.value))

    def map_Op(self, e):
        return self._key(e, e.op, e.ty, e.site if self.sites else None)

    def map_Call(self, e):
        return self._key(e, e.fn, e.ty, e.site if self.sites else None)

    def map_BLCall(self, e):
        return self._key(e, e.prim, e.ty)

    def map_Select(self, e):
        return self._key(e, e.ty)

    def map_Swizzle(self, e):
        return self._key(e, e.indices)

    def map_Construct(self, e):
        return self._key(e, e.ty)

    def map_Piecewise(self, e):
        return self._key(e, e.ty, e.site if self.sites else None, repr(e.form))

    def map_LoopVar(self, e):
        return self._key(e, e.owner, e.index, e.ty)

    def map_Loop(self, e):  # its body by its own keys (a DAG of its own: clbl.ir.loops)
        body = Keys(self.sites)
        return self._key(e, e.owner, e.states, e.count, *(body(x) for x in e.next + (e.stop,)))

    def map_LoopOut(self, e):
        return self._key(e, e.index, e.ty)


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
    if isinstance(x, N.Op) and x.op == "sub" and x.ty == "float":  # −(a − b) is b − a exactly
        return make_op("sub", (x.args[1], x.args[0]), x.ty, x.site)
    return make_op("neg", (x,), x.ty)


def difference(a: N.Expr, b: N.Expr, keys: Keys) -> N.Expr:
    """a − b, with no re-association or scaling: a comparison of integer-valued values is
    exactly 0 on whole intervals, and dividing (k % 3) − 1 by 3 made that ±1e-8."""
    if _fconst(b) and b.value == 0.0:
        return a
    if _fconst(a) and a.value == 0.0:
        return neg(b)
    return op("sub", (a, b), "float", None, keys)


def _call_of(e: N.Expr, *names) -> TypeGuard[N.Call]:
    return isinstance(e, N.Call) and e.fn in names and e.ty == "float"


_RANGES = {"sin": (-1.0, 1.0), "cos": (-1.0, 1.0), "fract": (0.0, 1.0), "saturate": (0.0, 1.0),
           "smoothstep": (0.0, 1.0), "abs": (0.0, math.inf), "sqrt": (0.0, math.inf),
           "exp": (0.0, math.inf), "exp2": (0.0, math.inf), "length": (0.0, math.inf)}


def bounds(e: N.Expr, depth: int = 0, memo: dict | None = None) -> tuple[float, float]:
    """An interval holding every value of e (interval arithmetic on its structure, 32 levels
    deep); ``memo`` (id → (interval, node)) shares the work between calls on one DAG, where a
    node first bounded deep, its interval cut short, stays that wide (an interval is only ever
    too wide)."""
    if memo is None:
        memo = {}
    found = memo.get(id(e))
    if found is not None:
        return found[0]
    out = _bounds(e, depth, memo)
    memo[id(e)] = (out, e)
    return out


def _bounds(e: N.Expr, depth: int, memo: dict) -> tuple[float, float]:
    inf = (-math.inf, math.inf)
    if depth > 32:
        return inf
    if _fconst(e):
        return e.value, e.value
    if isinstance(e, N.Call) and e.fn in _RANGES:
        return _RANGES[e.fn]
    if isinstance(e, N.Select):
        (a, b), (c, d) = bounds(e.then, depth + 1, memo), bounds(e.otherwise, depth + 1, memo)
        return min(a, c), max(b, d)
    if not isinstance(e, N.Op) or e.ty != "float":
        return inf
    if e.op == "neg":
        lo, hi = bounds(e.args[0], depth + 1, memo)
        return -hi, -lo
    if e.op == "mul" and e.args[0] == e.args[1]:
        lo, hi = bounds(e.args[0], depth + 1, memo)
        return (0.0 if lo <= 0.0 <= hi else min(lo * lo, hi * hi)), max(lo * lo, hi * hi)
    if e.op in ("add", "sub", "mul"):
        (a, b), (c, d) = (bounds(x, depth + 1, memo) for x in e.args)
        if e.op == "add":
            return a + c, b + d
        if e.op == "sub":
            return a - d, b - c
        with np.errstate(invalid="ignore"):
            products = [x * y for x in (a, b) for y in (c, d)]
        if any(math.isnan(p) for p in products):
            return inf
        return min(products), max(products)
    return inf


def nonnegative(e: N.Expr) -> bool:
    """Whether e ≥ 0 wherever it is defined (squares, abs, 0.6 + 0.25·sin(x)...)."""
    return bounds(e)[0] >= 0.0


# a comparison with min or max on one side is a condition on each argument:
# min(x, y) < c ⟺ x < c || y < c; max(x, y) < c ⟺ x < c && y < c (the other way for > c)
_SPREAD = {("min", True): "or", ("max", True): "and", ("min", False): "and",
           ("max", False): "or"}


def compare(op: str, a: N.Expr, b: N.Expr, site, keys: Keys) -> N.Expr:
    """``a op b`` for float scalars as ``g > 0`` or ``g ≥ 0``: comparisons of min/max become
    conditions on their arguments, of abs(x) with a constant two comparisons of x, of sqrt(x)
    (x ≥ 0) with a constant c ≥ 0 one of x with c² (all exact); a comparison the interval
    bounds decide is that constant (``step(-0.2, fract(x))`` is 1 at every pixel, and a blurred
    comparison of it would not be)."""
    decided = _decided(op, a, b, keys.bounds)
    if decided is not None:
        return N.Const(decided, "bool")
    below = op in ("lt", "le")  # a below b
    chosen = _compare_select(op, a, b, site, keys)
    if chosen is not None:
        return chosen
    for side, other, is_left in ((a, b, True), (b, a, False)):
        if _call_of(side, "min", "max"):
            logic = _SPREAD[(side.fn, below == is_left)]
            parts = [compare(op, x, other, site, keys) if is_left else
                     compare(op, other, x, site, keys) for x in side.args]
            return make_op(logic, tuple(parts), "bool")
    if _call_of(a, "abs") and _fconst(b) or _call_of(b, "abs") and _fconst(a):
        x, c, flipped = (a.args[0], b, False) if _call_of(a, "abs") else (
            cast(N.Call, b).args[0], a, True)  # (else b is the abs call)
        mirror = {"lt": "gt", "le": "ge", "gt": "lt", "ge": "le"}
        inner = mirror[op] if flipped else op  # |x| op' c
        near = inner in ("lt", "le")  # |x| < c ⟺ x < c && −x < c; |x| > c ⟺ x > c || −x > c
        both = (compare(inner, x, c, site, keys), compare(inner, neg(x), c, site, keys))
        return make_op("and" if near else "or", both, "bool")
    for side, other, is_left in ((a, b, True), (b, a, False)):
        square = None
        if _call_of(side, "sqrt") and nonnegative(side.args[0]):
            square = side.args[0]
        elif _call_of(side, "length"):  # length(v) op c ⟺ Σ v_i² op c² (c ≥ 0)
            square = sum_of_squares(components(side.args[0]), keys)
        if square is not None and nonnegative(other):  # both sides ≥ 0: square them
            c2 = const(other.value * other.value, "float") if _fconst(other) else make_op(
                "mul", (other, other), "float")
            return compare(op, square, c2, site, keys) if is_left else compare(
                op, c2, square, site, keys)
    for side, other in ((a, b), (b, a)):  # a·b > 0 ⟺ sign(a)·sign(b) > 0, exactly
        if (_fconst(other) and other.value == 0.0 and isinstance(side, N.Op) and side.op == "mul"
                and not any(map(_fconst, side.args))
                and not all(_call_of(x, "sign") for x in side.args)):
            signs = call("sign", (side,), "float", None, keys)
            return compare(op, signs, other, site, keys) if side is a else compare(
                op, other, signs, site, keys)
    strict, swap = COMPARE[op]
    g = difference(b, a, keys) if swap else difference(a, b, keys)
    return make_op(strict, (g, ZERO), "bool", site)


def _decided(op: str, x: N.Expr, y: N.Expr, memo: dict) -> bool | None:
    """``x op y`` where the bounds of x and y decide it (True or False), else None."""
    (a, b), (c, d) = bounds(x, memo=memo), bounds(y, memo=memo)
    if op in ("lt", "le"):
        (a, b), (c, d) = (c, d), (a, b)  # x < y ⟺ y > x
        op = "gt" if op == "lt" else "ge"
    if a > d or (op == "ge" and a >= d):
        return True
    if b < c or (op == "gt" and b <= c):
        return False
    return None


def _compare_select(op: str, a: N.Expr, b: N.Expr, site, keys: Keys) -> N.Expr | None:
    """A comparison with a select on one side whose branch the bounds decide, as a condition
    on the select's own: select(c, x, k) > t with k > t never true is c && x > t, and so on.
    A helper that returns a sentinel height of −1 outside its disc, compared with a running
    maximum that starts at −1, is then the disc test and the height test, as a nested if
    writes them."""
    for side, other, is_left in ((a, b, True), (b, a, False)):
        if not (isinstance(side, N.Select) and side.ty == "float"):
            continue
        # (each branch in the select's place: x op t, or t op x)
        pairs = [(x, other) if is_left else (other, x) for x in (side.then, side.otherwise)]
        verdicts = [_decided(op, left, right, keys.bounds) for left, right in pairs]
        if verdicts == [None, None]:
            continue
        c = side.cond
        then, other_part = (N.Const(v, "bool") if v is not None else
                            compare(op, left, right, site, keys)
                            for v, (left, right) in zip(verdicts, pairs))
        if verdicts[0] is not None and verdicts[1] is not None:  # both decided
            if verdicts[0] == verdicts[1]:
                return then
            return c if verdicts[0] else make_op("not", (c,), "bool")
        if verdicts[1] is False:  # c && (x op t)
            return make_op("and", (c, then), "bool")
        if verdicts[1] is True:  # !c || (x op t)
            return make_op("or", (make_op("not", (c,), "bool"), then), "bool")
        if verdicts[0] is False:  # !c && (y op t)
            return make_op("and", (make_op("not", (c,), "bool"), other_part), "bool")
        return make_op("or", (c, other_part), "bool")  # c || (y op t)
    return None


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


#: the longest && or || chain a select is written out as selects on each term (the spellings of
#: nested ifs and of && reach one IR); a longer one is a loop's break or return mask, which
#: grows by a term an iteration: written out, every variable's select at iteration k would be
#: k selects, and the IR quadratic in the iterations (a 60-iteration escape loop: 12,826 nodes)
MAX_CHAIN = 8


def _chain(cond: N.Expr, op: str) -> list[N.Expr]:
    """The terms of a chain of one boolean operator, in order, found without recursion: a
    loop unrolled 4095 times with an early return is a chain of thousands of ||."""
    terms, stack = [], [cond]
    while stack:
        c = stack.pop()
        if isinstance(c, N.Op) and c.op == op:
            stack.extend(reversed(c.args))
        else:
            terms.append(c)
    return terms


def _select(cond: N.Expr, a: N.Expr, b: N.Expr, keys: Keys) -> N.Expr:
    if a.ty == "bool":
        return make_select(cond, a, b)
    if isinstance(cond, N.Op):
        if cond.op == "not":
            return select(cond.args[0], b, a, keys)
        if cond.op in ("and", "or"):
            terms = _chain(cond, cond.op)
            if len(terms) > MAX_CHAIN:  # (a loop's break mask: one select on the shared chain)
                return make_select(cond, a, b)
            for c in reversed(terms):
                if cond.op == "and":  # c1 && c2 && ...: select(c1, select(c2, ..., b), b)
                    a = select(c, a, b, keys)
                else:  # c1 || c2 || ...: select(c1, a, select(c2, a, ...))
                    b = select(c, a, b, keys)
            return a if cond.op == "and" else b
        if cond.op in ("eq", "ne") and cond.args[0].ty == "bool":
            x, y = cond.args
            same, other = (a, b) if cond.op == "eq" else (b, a)
            return select(x, select(y, same, other, keys), select(y, other, same, keys), keys)
    if _fconst(a) and _fconst(b) and a.value < b.value:
        flipped = negate(cond, keys)
        if flipped is not None:
            return make_select(flipped, b, a)
    if isinstance(a, N.Select) or isinstance(b, N.Select):
        flipped = negate(cond, keys)
        known = (keys.plain(cond), None if flipped is None else keys.plain(flipped))
        a, b = _assume(a, known, True, keys), _assume(b, known, False, keys)
    return make_select(cond, a, b)


#: how many selects deep a branch is simplified under its select's condition (_assume)
ASSUME_DEPTH = 4


def _assume(e: N.Expr, known: tuple, value: bool, keys: Keys, depth: int = ASSUME_DEPTH
            ) -> N.Expr:
    """``e`` where a condition is known to be ``value`` (``known``: the keys of it and of its
    negation): a select nested in e (through selects only, up to ASSUME_DEPTH) on the same
    condition, or on its negation, takes its branch.  In the branch of an if that tests a disc,
    the helper's value that was the disc's colour or a sentinel is the colour."""
    if depth == 0 or not isinstance(e, N.Select) or e.ty == "bool":
        return e
    memo = keys.assumed
    index = (id(e), known, value, depth)
    if index in memo:
        return memo[index][0]
    key = keys.plain(e.cond)
    same, opposite = key == known[0], key == known[1]
    if same or opposite:
        out = _assume(e.then if value == same else e.otherwise, known, value, keys, depth - 1)
    else:
        then = _assume(e.then, known, value, keys, depth - 1)
        other = _assume(e.otherwise, known, value, keys, depth - 1)
        # (its branches are canonical already: the select is rebuilt, not made again)
        out = e if then is e.then and other is e.otherwise else make_select(e.cond, then, other)
    memo[index] = (out, e)  # (e kept alive: its id stays its own)
    return out


def _distribute(op: str, a: N.Expr, b: N.Expr, keys: Keys) -> N.Expr | None:
    """k op select(c, x, y) with constants k, x, y as select(c, k op x, k op y)."""
    for s, k, left in ((b, a, True), (a, b, False)):
        if isinstance(s, N.Select) and _fconst(k) and _fconst(s.then) and _fconst(s.otherwise):
            x, y = ((k, s.then), (k, s.otherwise)) if left else ((s.then, k), (s.otherwise, k))
            return select(s.cond, make_op(op, x, "float"), make_op(op, y, "float"), keys)
    return None


def op(name: str, args: tuple, ty: str, site, keys: Keys) -> N.Expr:
    if name in COMPARE and args[0].ty == "float":
        a, b = args
        return compare(name, a, b, site, keys)
    if ty == "bool" and name in (*COMPARE, "eq", "ne") and args[0].ty == "int":
        a, b = args
        lifted = int_compare(name, a, b, site, keys)
        if lifted is not None:
            return lifted
    if ty != "float" or name == "bits":  # (a float read from an int's bits)
        return make_op(name, args, ty, site)
    if name == "neg":
        return neg(args[0])
    a, b = args
    if name in ("add", "sub") and _fconst(b) and b.value == 0.0:
        return a  # x ± 0 is x
    if name == "add" and _fconst(a) and a.value == 0.0:
        return b
    if name in ("mul", "div") and _fconst(b) and b.value == 1.0 or (
            name == "mul" and _fconst(a) and a.value == 1.0):
        return b if _fconst(a) and a.value == 1.0 and name == "mul" else a  # x·1 is x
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
    if name == "sub":
        rest = _minus_floor(a, b)
        if rest is not None:
            fr, c = rest  # x − floor(x) is fract(x), exactly as GLSL defines fract
            return fr if c is None else op("sub", (fr, c), ty, None, keys)
    if name in ("add", "sub", "mul", "div"):
        moved = _distribute(name, a, b, keys)
        if moved is not None:
            return moved
    return make_op(name, args, ty, site)


def _minus_floor(a: N.Expr, b: N.Expr):
    """(fract(a), c) where b is floor(a) + c (c None for b = floor(a)), else None: the
    difference's dataflow width would add those of a and floor(a), twice fract's."""
    def floor_of(e: N.Expr) -> TypeGuard[N.Call]:
        return isinstance(e, N.Call) and e.fn == "floor" and e.args[0] == a

    if floor_of(b):
        return make_call("fract", (a,), "float", b.site), None
    if isinstance(b, N.Op) and b.op == "add":
        for f, c in (b.args, b.args[::-1]):
            if floor_of(f) and _fconst(c):
                return make_call("fract", (a,), "float", f.site), c
    return None


_INT_CALLS = {"abs", "sign", "min", "max", "clamp"}


def lift(e: N.Expr, keys: Keys) -> N.Expr | None:
    """An int expression computed in float, or None if it is not built from int(float),
    int constants, + − × ÷ % by constants, abs/sign/min/max/clamp and selects: int(x) is
    trunc(x), a % c is a − c·trunc(a/c), a / c is trunc(a/c) (exact for |values| < 2^24)."""
    if e.ty != "int":
        return None
    if id(e) not in keys.lifted:
        keys.lifted[id(e)] = (e, _lift(e, keys))  # (e kept alive: its id stays its own)
    return keys.lifted[id(e)][1]


def _lift(e: N.Expr, keys: Keys) -> N.Expr | None:
    if isinstance(e, N.Const):
        return const(float(e.value), "float")
    if isinstance(e, N.Construct):
        x = e.args[0]
        return call("trunc", (x,), "float", None, keys) if x.ty == "float" else None
    if isinstance(e, N.Select):
        a, b = lift(e.then, keys), lift(e.otherwise, keys)
        return None if a is None or b is None else select(e.cond, a, b, keys)
    if isinstance(e, N.Call) and e.fn in _INT_CALLS:
        args = [lift(a, keys) for a in e.args]
        return None if None in args else call(e.fn, tuple(args), "float", e.site, keys)
    if not isinstance(e, N.Op):
        return None
    if e.op in ("div", "mod"):
        a, b = lift(e.args[0], keys), e.args[1]
        if a is None or not (isinstance(b, N.Const) and b.value != 0):
            return None
        c = const(float(b.value), "float")
        q = call("trunc", (op("div", (a, c), "float", None, keys),), "float", None, keys)
        return q if e.op == "div" else op("sub", (a, op("mul", (c, q), "float", None, keys)),
                                          "float", None, keys)
    if e.op not in ("add", "sub", "mul", "neg"):
        return None
    args = [lift(a, keys) for a in e.args]
    return None if None in args else op(e.op, tuple(args), "float", None, keys)


def int_compare(name: str, a: N.Expr, b: N.Expr, site, keys: Keys) -> N.Expr | None:
    """A comparison of int expressions as one of floats (a % c == 0 as mod(a, c) == 0: the
    same divisibility test, in a form the piecewise algebra reduces)."""
    for x, y in ((a, b), (b, a)):
        if (name in ("eq", "ne") and isinstance(x, N.Op) and x.op == "mod"
                and isinstance(x.args[1], N.Const) and x.args[1].value != 0
                and isinstance(y, N.Const) and y.value == 0):
            inner = lift(x.args[0], keys)
            if inner is not None:
                c = const(abs(float(x.args[1].value)), "float")
                return make_op(name, (call("mod", (inner, c), "float", None, keys), ZERO),
                               "bool")
    la, lb = lift(a, keys), lift(b, keys)
    if la is None or lb is None:
        return None
    return compare(name, la, lb, site, keys) if name in COMPARE else make_op(name, (la, lb),
                                                                            "bool")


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
    if (fn == "saturate" or fn == "clamp" and args[1] == ZERO and args[2] == ONE) and _call_of(
            args[0], "sign"):
        # saturate(sign(x)) is 1 where x > 0 and 0 elsewhere (sign(0) = 0): HLSL's spelling of
        # a step, the same select (a candidate comparison) as x > 0 ? 1 : 0
        (x,) = args[0].args
        return select(compare("gt", x, ZERO, site, keys), ONE, ZERO, keys)
    if fn == "sign" and _call_of(args[0], "sign"):
        return args[0]  # sign(sign(x)) = sign(x)
    if fn == "sign" and isinstance(args[0], N.Op) and args[0].op == "mul":
        a, b = args[0].args  # sign(a·b) = sign(a)·sign(b)
        return op("mul", (call("sign", (a,), ty, site, keys), call("sign", (b,), ty, site, keys)),
                  ty, None, keys)
    if fn == "sqrt" and isinstance(args[0], N.Op) and args[0].op == "mul" and (
            args[0].args[0] == args[0].args[1]):
        return make_call("abs", (args[0].args[0],), ty, args[0].site)  # sqrt(x·x) = |x|
    if fn == "sqrt":  # sqrt(x² + y² (+ ...)) = length(vec(x, y, ...))
        parts = squares_of(args[0])
        if parts is not None and 2 <= len(parts) <= 4:
            return N.Call("length", (N.Construct(T.vec_of(len(parts)), tuple(parts)),), ty)
    if fn == "mix" and _fconst(args[0]) and _fconst(args[1]):  # a + (b − a)·t
        span = const(args[1].value - args[0].value, "float")
        return op("add", (args[0], op("mul", (span, args[2]), ty, None, keys)), ty, None, keys)
    if fn == "clamp" and args[1] == ZERO and args[2] == ONE:
        return make_call("saturate", (args[0],), ty, site)
    return make_call(fn, args, ty, site)


def squares_of(e: N.Expr) -> list[N.Expr] | None:
    """[x, y, ...] where e is x·x + y·y + ... (a sum of squares), else None."""
    if isinstance(e, N.Op) and e.op == "mul" and e.args[0] == e.args[1]:
        return [e.args[0]]
    if isinstance(e, N.Op) and e.op == "add":
        a, b = squares_of(e.args[0]), squares_of(e.args[1])
        return None if a is None or b is None else a + b
    return None


def sum_of_squares(parts, keys: Keys) -> N.Expr:
    total = None
    for p in parts:
        term = op("mul", (p, p), "float", None, keys)
        total = term if total is None else op("add", (total, term), "float", None, keys)
    if total is None:
        raise ValueError("a sum of no squares")
    return total


def _power(x: N.Expr, n: int, site) -> N.Expr:
    if n == 0:
        return ONE
    if n == 1:
        return x
    square = make_op("mul", (x, x), "float", site)
    return {2: square, 3: make_op("mul", (square, x), "float"),
            4: make_op("mul", (square, square), "float")}[n]


# ---- the pass ---------------------------------------------------------------------------------
