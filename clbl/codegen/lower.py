"""Lowering: the IR DAG → straight-line C (a list of single-assignment
temporaries and one C expression per output component).

Vectors are scalarized: every vecN node becomes N component expressions, so
the target only ever sees scalars, which on OpenCL are whole SIMD lanes
(``lanef``).  A node used more than once, every call and select, and any
expression that grew deep are hoisted into ``const`` temporaries; the rest is
inlined.  The pass is iterative and memoized by node identity, so it is linear
in the DAG size and has no recursion limit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np

from clbl.builtins import BUILTINS
from clbl.codegen.ctree import (MAX_INLINE_DEPTH, CBin, CCall, CDecl, CExpr, CGuard, CIndex,
                                 CLit, CLoop, CName, CStateLoop, CUn, fmt, nesting)
from clbl.ir import loops
from clbl.ir import nodes as N
from clbl.ir.mapper import lazy_sides, use_counts, walk
from clbl.lang import types as T
from clbl.library import resolve
from clbl.library.primitives import function_name, vector_args

_C_OPS = {"add": "+", "sub": "-", "mul": "*", "div": "/", "mod": "%", "lt": "<", "le": "<=",
          "gt": ">", "ge": ">=", "eq": "==", "ne": "!=", "and": "&", "or": "|",
          # integer bit operations
          "band": "&", "bor": "|", "bxor": "^", "shl": "<<", "shr": ">>"}


@dataclass
class Lowered:
    """Straight-line code: temporaries in order, then the output components."""

    decls: list  # CDecl, or CLoop (library bodies)
    outputs: list[CExpr]


class Lowering:
    """Scalarizes IR into C for a target (see :class:`clbl.codegen.opencl.OpenCLTarget`)."""

    def __init__(self, target):
        self.target = target
        self.decls: list = []
        self.depth: dict[int, int] = {}
        self.temps = 0

    def lower(self, root: N.Expr) -> Lowered:
        self.counts = use_counts(root)
        self.loop_deps = _loop_deps(root)
        self.shared = _shared_by_sides(root)
        self.bound: frozenset = frozenset()
        comps: dict[int, list[CExpr]] = {}
        self._lower_scope(root, comps)
        return Lowered(self.decls, comps[id(root)])

    def _lower_scope(self, root: N.Expr, comps) -> None:
        """Lower the nodes of ``root`` not yet lowered whose loop variables are all bound here
        (the others wait for the loop that binds them: see map_Sum)."""
        for e in walk(root):
            if id(e) in comps or not self.loop_deps.get(id(e), frozenset()) <= self.bound:
                continue
            self._lower_node(e, comps)

    def _lower_node(self, e: N.Expr, comps) -> None:
        parts = getattr(self, "map_" + type(e).__name__)(e, comps)
        if isinstance(e, N.Loop):  # its state variables' names, per state variable
            comps[id(e)] = parts
            return
        hoist = self.counts.get(id(e), 0) > 1 or isinstance(
            e, (N.Call, N.Select, N.BLCall, N.LibCall))
        comps[id(e)] = [self.hoist(p, e.ty) if hoist or self._deep(p) else p for p in parts]

    # helpers
    def hoist(self, expr: CExpr, ty: str) -> CExpr:
        if isinstance(expr, (CName, CLit)):
            return expr
        name = f"t{self.temps}"
        self.temps += 1
        self.decls.append(CDecl(self.target.scalar_type(ty), name, expr))
        return CName(name)

    def _deep(self, expr: CExpr) -> bool:
        return nesting(expr, self.depth) > MAX_INLINE_DEPTH

    @staticmethod
    def _scalar_ty(ty: str) -> str:
        return "float" if T.is_float(ty) else ty

    # node kinds
    def map_Const(self, e, comps):
        return [self.target.literal(e.value, e.ty)]

    def map_Input(self, e, comps):
        return self.target.input(e.name, e.ty)

    def map_Uniform(self, e, comps):
        return self.target.uniform(e)

    def map_Param(self, e, comps):
        return [self.target.param(e.index)]

    def map_BLCall(self, e, comps):
        args = [comps[id(a)] for a in e.args]
        if vector_args(e.prim):  # noise: one call on all components
            flat = [x for a in args for x in a]
            return [self.call_lib(function_name(e.prim), flat, ["float"] * len(flat))]
        # a library function (clbl.library): (x, w) componentwise, constant int arguments
        # (pown's exponent) part of the function's name
        consts = [cast(int, a.value) for a in e.args[2:] if isinstance(a, N.Const)]
        if len(consts) != len(e.args) - 2:
            raise ValueError(f"{e.prim}: its integer argument must be a constant")
        fn = function_name(e.prim, *consts)
        n = max(len(a) for a in args[:2])
        return [self.call_lib(fn, [a[i % len(a)] for a in args[:2]], ["float", "float"])
                for i in range(n)]

    def map_LibCall(self, e, comps):
        return [self.call_lib(e.fn, [comps[id(a)][0] for a in e.args], [a.ty for a in e.args])]

    def call_lib(self, fn: str, args: list[CExpr], types: list[str]) -> CExpr:
        """A library function or intrinsic (clbl.library.registry) as the target spells it."""
        spelling, template = resolve(fn, self.target.name)
        args = [self.target.arg(a, ty) for a, ty in zip(args, types)]
        if template:
            return CLit("(" + spelling.format(*(fmt(a) for a in args)) + ")")
        return CCall(spelling, tuple(args))

    def map_Table(self, e, comps):
        (index,) = comps[id(e.index)]
        lookup = getattr(self.target, "index", None)
        return [lookup(e.name, index, e.ty) if lookup else CIndex(e.name, index)]

    def map_Sum(self, e, comps):
        """A loop: the body's nodes that read ``e.var`` are lowered into the loop's block (the
        invariant ones are already lowered outside), then forgotten, since another loop may
        bind the same name."""
        (lo,), (hi,) = comps[id(e.lo)], comps[id(e.hi)]
        outer, bound = self.decls, self.bound
        self.decls, self.bound = [], bound | {e.var}
        before = set(comps)
        self._lower_scope(e.body, comps)
        (value,) = comps[id(e.body)]
        body = self.decls
        self.decls, self.bound = outer, bound
        for key in set(comps) - before:
            if e.var in self.loop_deps.get(key, ()):
                del comps[key]
        acc = f"t{self.temps}"
        self.temps += 1
        self.decls.append(CLoop(e.var, lo, hi, acc, self.target.scalar_type(e.ty), body, value))
        return [CName(acc)]

    def map_Loop(self, e, comps):
        """A loop that stays a loop: its state in mutable variables, its body (a DAG of its own,
        reading the state and the invariant arguments) lowered into the loop's block, each next
        value and the stop condition into a temporary before any state variable changes."""
        # (the invariant values in temporaries before the loop, not recomputed per iteration)
        args = [[self.hoist(x, a.ty) for x in comps[id(a)]] for a in e.args]
        names, state = [], []
        for i in range(e.states):
            ty = self._scalar_ty(e.args[i].ty)
            slot = []
            for x in args[i]:
                name = f"t{self.temps}"
                self.temps += 1
                slot.append(name)
                state.append((self.target.scalar_type(ty), name, self.target.arg(x, ty), ty))
            names.append(slot)
        order = loops.body_order(e)
        outer_decls, outer_counts = self.decls, self.counts
        self.decls, self.counts = [], {}
        for node in order:
            for c in node.children():
                self.counts[id(c)] = self.counts.get(id(c), 0) + 1
        body: dict = {}
        # (the placeholders first, those a lazy side reads among them: a guard lowers its
        # fallback from what is lowered already)
        for var in loops.placeholders(e):
            i = var.index
            body[id(var)] = [CName(n) for n in names[i]] if i < e.states else args[i]
        for node in order:
            if id(node) not in body:
                self._lower_node(node, body)
        mutable = {name for _, name, _, _ in state}
        nxt = []
        for x, (ty, _, _, scalar) in zip([c for x in e.next for c in body[id(x)]], state):
            nxt.append(self._fresh(x, scalar, mutable))
        stop = self._fresh(body[id(e.stop)][0], "bool", mutable)
        block = self.decls
        self.decls, self.counts = outer_decls, outer_counts
        counter = f"t{self.temps}"
        self.temps += 1
        self.decls.append(CStateLoop(e.count, tuple((ty, name, init) for ty, name, init, _ in state),
                                     block, tuple(nxt), stop, counter))
        return names

    def _fresh(self, expr: CExpr, ty: str, mutable: set) -> CExpr:
        """``expr`` in a temporary that no state update changes (a literal, or a temporary's
        name, as it is)."""
        if isinstance(expr, CLit):
            return self.target.arg(expr, ty)
        if isinstance(expr, CName) and expr.name not in mutable:
            return expr
        name = f"t{self.temps}"
        self.temps += 1
        self.decls.append(CDecl(self.target.scalar_type(ty), name, expr))
        return CName(name)

    def map_Guard(self, e, comps):
        """The value in mutable variables; where a component is not finite (NaN: x != x, an
        infinity: |x| > FLT_MAX, as isnan and isinf are), or where ``cond`` holds, the
        fallback, lowered into the branch (its nodes the value shares are computed already,
        outside)."""
        ty = self._scalar_ty(e.ty)
        values = comps[id(e.value)]
        state, checks = [], []
        for x in values:
            name = f"t{self.temps}"
            self.temps += 1
            state.append((self.target.scalar_type(ty), name, self.target.arg(x, ty)))
        largest = N.Const(float(np.finfo(np.float32).max), "float")
        if e.cond is not None:
            checks = [e.cond]
        for i in range(len(values) if e.cond is None else 0):
            c = e.value if T.size(e.ty) == 1 else N.Swizzle(e.value, (i,), "float")
            checks += [N.Op("ne", (c, c), "bool"),
                       N.Op("gt", (N.Call("abs", (c,), "float"), largest), "bool")]
        bad = checks[0]
        for c in checks[1:]:
            bad = N.Op("or", (bad, c), "bool")
        self._lower_scope(bad, comps)
        if e.cond is not None:  # what the other side or the rest needs too: once, outside
            for x in walk(e.fallback):
                if (id(x) in self.shared and id(x) not in comps
                        and self.loop_deps.get(id(x), frozenset()) <= self.bound):
                    self._lower_node(x, comps)
        flag = self._fresh(comps[id(bad)][0], "bool", set())
        outer_decls = self.decls
        self.decls = []
        inner = dict(comps)
        order = walk(e.fallback)
        for x in order:  # (its nodes used twice become temporaries, as the value's do)
            for c in x.children():
                self.counts[id(c)] = self.counts.get(id(c), 0) + 1
        for x in order:
            if id(x) not in inner:
                self._lower_node(x, inner)
        fallback = tuple(self._fresh(x, ty, set()) for x in inner[id(e.fallback)])
        body, self.decls = self.decls, outer_decls
        self.decls.append(CGuard(tuple(state), flag, body, fallback))
        return [CName(name) for _, name, _ in state]

    def map_LoopOut(self, e, comps):
        return [CName(n) for n in comps[id(e.loop)][e.index]]

    def map_Op(self, e, comps):
        args = [comps[id(a)] for a in e.args]
        if e.op == "neg":
            return [CUn("-", x) for x in args[0]]
        if e.op == "not":
            return [CUn("!", x) for x in args[0]]
        if e.op == "bnot":
            return [CUn("~", x) for x in args[0]]
        if e.op == "bits":  # reinterpret the 32 bits
            return [self.target.bitcast(x, self._scalar_ty(e.args[0].ty), e.ty) for x in args[0]]
        a, b = args
        if e.op in ("shl", "shr"):  # the amount as the target wants it beside the value
            b = [self.target.shift_amount(x, e.args[1].ty, e.ty) for x in b]
        n = max(len(a), len(b))
        ops = getattr(self.target, "ops", _C_OPS)
        if e.op in ("div", "mod") and e.ty in ("int", "uint"):
            guard = not (isinstance(e.args[1], N.Const) and e.args[1].value not in (0, -1))
            return [self._integer_division(e.op, e.ty, a[i % len(a)], b[i % len(b)], ops, guard)
                    for i in range(n)]
        out = []
        for i in range(n):
            x, y = a[i % len(a)], b[i % len(b)]
            if isinstance(x, CLit) and isinstance(y, CLit):
                # two literals (a uniform's compiled-in value and a constant): one lane-typed,
                # or OpenCL would compare scalars, whose true (1) selects like false
                x = self.target.arg(x, self._scalar_ty(e.args[0].ty))
            out.append(CBin(ops[e.op], x, y))
        return out

    def _integer_division(self, op: str, ty: str, x: CExpr, y: CExpr, ops,
                          guard: bool = True) -> CExpr:
        """``x / y`` or ``x % y`` of ints with the meaning every evaluator gives it
        (clbl.ir.evaluate): C's, rounding towards zero, and x / 0 = 0, x % 0 = x,
        INT_MIN / -1 = INT_MIN (wrapped), INT_MIN % -1 = 0.  C leaves the last ones undefined
        (PoCL gave -1 for 3 / 0), so where the divisor may be 0 or -1 (``guard``) it is 1 there
        and the result chosen by select.  GLSL leaves ``%`` of a negative int undefined (Mesa
        takes the bits as unsigned): a target's ``remainder`` spells it out."""
        remainder = getattr(self.target, "remainder", None) if ty == "int" else None
        if not guard:
            if op == "div":
                return CBin("/", x, y)
            return remainder(self.hoist(x, ty), self.hoist(y, ty)) if remainder else CBin(
                "%", x, y)
        x, y = self.hoist(x, ty), self.hoist(y, ty)
        zero, one = self.target.literal(0, ty), self.target.literal(1, ty)
        by_zero = self.hoist(CBin("==", y, self.target.arg(zero, ty)), "bool")
        bad = by_zero
        if ty == "int":
            overflow = CBin(ops["and"], CBin("==", x, self.target.arg(self.target.literal(
                -2**31, ty), ty)), CBin("==", y, self.target.arg(self.target.literal(-1, ty), ty)))
            bad = CBin(ops["or"], by_zero, overflow)
        divisor = self.hoist(self.target.select(bad, one, y, ty), ty)
        if op == "div":
            return self.target.select(by_zero, zero, CBin("/", x, divisor), ty)
        rest = remainder(x, divisor) if remainder else CBin("%", x, divisor)
        return self.target.select(by_zero, x, rest, ty)

    def map_Select(self, e, comps):
        (cond,) = comps[id(e.cond)]
        ty = self._scalar_ty(e.ty)
        return [self.target.select(cond, a, b, ty)
                for a, b in zip(comps[id(e.then)], comps[id(e.otherwise)])]

    def map_Piecewise(self, e, comps):
        return comps[id(e.body)]

    def map_Swizzle(self, e, comps):
        base = comps[id(e.base)]
        return [base[i] for i in e.indices]

    def map_Construct(self, e, comps):
        if not T.is_vector(e.ty):
            (arg,) = e.args
            (x,) = comps[id(arg)][:1]
            return [self.target.convert(x, self._scalar_ty(arg.ty), e.ty)]
        parts = [x for a in e.args for x in comps[id(a)]]
        n = T.size(e.ty)
        return parts * n if len(parts) == 1 else parts[:n]

    def map_Call(self, e, comps):
        args = [comps[id(a)] for a in e.args]
        expand = getattr(self, "geo_" + e.fn, None)
        if expand is not None:
            return expand(*args)
        ty = self._scalar_ty(e.ty)
        if BUILTINS[e.fn].vector_args:  # clbl_pnoise(x, y): all components, one scalar
            return [self.target.call(e.fn, [x for a in args for x in a], ty)]
        n = max(len(a) for a in args)
        return [self.target.call(e.fn, [a[i % len(a)] for a in args], ty) for i in range(n)]

    # geometric builtins reduce over components
    def geo_dot(self, a, b):
        terms = [CBin("*", x, y) for x, y in zip(a, b)]
        total = terms[0]
        for t in terms[1:]:
            total = CBin("+", total, t)
        return [total]

    def geo_length(self, a):
        return [self.target.call("sqrt", self.geo_dot(a, a), "float")]

    def geo_distance(self, a, b):
        return self.geo_length([CBin("-", x, y) for x, y in zip(a, b)])

    def geo_normalize(self, a):
        a = [self.hoist(x, "float") for x in a]
        (length,) = self.geo_length(a)
        length = self.hoist(length, "float")
        return [CBin("/", x, length) for x in a]

    def geo_cross(self, a, b):
        return [CBin("-", CBin("*", a[1], b[2]), CBin("*", b[1], a[2])),
                CBin("-", CBin("*", a[2], b[0]), CBin("*", b[2], a[0])),
                CBin("-", CBin("*", a[0], b[1]), CBin("*", b[0], a[1]))]


def _shared_by_sides(root: N.Expr) -> set[int]:
    """Ids of the nodes a side of a lazy select (N.Guard with a condition) shares with the
    other side, with another lazy select or with the rest of the DAG: the lowering computes
    them once, outside the branches (a periodic blur's argument, a noise, is read by its near
    form and by its far one)."""
    regions = [walk(root)]
    for g in walk(root, fallbacks=lazy_sides):
        if isinstance(g, N.Guard) and g.cond is not None:
            regions.append(walk(g.fallback))
    if len(regions) == 1:
        return set()
    count: dict[int, int] = {}
    for region in regions:
        for e in region:
            count[id(e)] = count.get(id(e), 0) + 1
    return {i for i, c in count.items() if c > 1}


def _loop_deps(root: N.Expr) -> dict[int, frozenset]:
    """id → the loop variables (of the Sums in ``root``) a node reads, for the nodes reading any."""
    loop_vars = {e.var for e in walk(root) if isinstance(e, N.Sum)}
    if not loop_vars:
        return {}
    deps: dict[int, frozenset] = {}
    for e in walk(root):
        if isinstance(e, N.Input) and e.name in loop_vars:
            d = frozenset([e.name])
        else:
            d = frozenset().union(*(deps.get(id(c), frozenset()) for c in e.children()))
            if isinstance(e, N.Sum):
                d = d - {e.var}
        if d:
            deps[id(e)] = d
    return deps


def lower(root: N.Expr, target) -> Lowered:
    return Lowering(target).lower(root)
