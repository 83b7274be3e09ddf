"""The builtins elaboration writes out in other operations (clbl.builtins.EXPANDED): the
geometric ones of a normal here, the matrix functions in clbl.ir.aggregates.  What they
compute is then band-limited, differentiated and printed as any other IR."""

from __future__ import annotations

import numpy as np

from clbl import builtins as bi
from clbl.ir import aggregates as agg
from clbl.ir import nodes as N
from clbl.ir.make import const, make_call, make_op, make_select
from clbl.lang import types as T


def _dot(a: N.Expr, b: N.Expr) -> N.Expr:
    if T.size(a.ty) == 1:
        return make_op("mul", (a, b), "float")
    return make_call("dot", (a, b), "float")


def call(fn: str, args: list, ty: str, site: int | None = None):
    """``fn(args...)`` of result type ``ty``, written out; ``site``: a componentwise
    comparison's candidate site (each component's comparison keeps it)."""
    compares = bi.EXPANDED[fn].compares
    if compares:
        a, b = args
        return agg.Agg(ty, tuple(make_op(compares, (x, y), "bool", site) for x, y in zip(
            agg.components([a]), agg.components([b]))))
    if fn.endswith(("BitsToInt", "BitsToUint", "BitsToFloat")):
        kind = T.scalar_kind(ty)
        parts = [make_op("bits", (x,), kind) for x in agg.components(args)]
        if len(parts) == 1:
            return parts[0]
        return N.Construct(ty, tuple(parts)) if kind == "float" else agg.Agg(ty, tuple(parts))
    if fn in ("all", "any"):
        result = None
        for part in args[0].parts:
            result = part if result is None else make_op("and" if fn == "all" else "or",
                                                         (result, part), "bool")
        return result
    if fn in ("isnan", "isinf"):
        largest = const(float(np.finfo(np.float32).max), "float")
        tests = tuple(make_op("ne", (x, x), "bool") if fn == "isnan" else
                      make_op("gt", (make_call("abs", (x,), "float"), largest), "bool")
                      for x in agg.components(args))
        return tests[0] if len(tests) == 1 else agg.Agg(ty, tests)
    if fn == "not":
        return agg.Agg(ty, tuple(make_op("not", (x,), "bool") for x in args[0].parts))
    if fn == "reflect":  # I − 2·dot(N, I)·N
        i, n = args
        twice = make_op("mul", (const(2.0, "float"), _dot(n, i)), "float")
        return make_op("sub", (i, make_op("mul", (twice, n), ty)), ty)
    if fn == "refract":  # k = 1 − η²(1 − dot(N, I)²); k < 0: 0, else η·I − (η·dot(N, I) + √k)·N
        i, n, eta = args
        d = _dot(n, i)
        one = const(1.0, "float")
        k = make_op("sub", (one, make_op("mul", (make_op("mul", (eta, eta), "float"), make_op(
            "sub", (one, make_op("mul", (d, d), "float")), "float")), "float")), "float")
        scale = make_op("add", (make_op("mul", (eta, d), "float"), make_call(
            "sqrt", (k,), "float")), "float")
        bent = make_op("sub", (make_op("mul", (eta, i), ty), make_op("mul", (scale, n), ty)), ty)
        zero = const(0.0, "float") if ty == "float" else N.Construct(ty, (const(0.0, "float"),))
        return make_select(make_op("lt", (k, const(0.0, "float")), "bool"), zero, bent)
    if fn == "faceforward":  # dot(Nref, I) < 0 ? N : −N
        n, i, nref = args
        return make_select(make_op("lt", (_dot(nref, i), const(0.0, "float")), "bool"), n,
                           make_op("neg", (n,), ty))
    return agg.call(fn, args, ty)
