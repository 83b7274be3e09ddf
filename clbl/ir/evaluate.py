"""numpy evaluation of an IR DAG over pixels: the oracle for transformed shaders
(the source interpreter cannot run band-limited IR).  float32 like the device;
band-limited primitives use their numpy references."""

from __future__ import annotations

import numpy as np

from clbl import builtins as bi
from clbl.ir import nodes as N
from clbl.ir.mapper import walk
from clbl.lang import types as T

_DT = {"float": np.float32, "int": np.int32, "bool": np.bool_}
_OPS = {"add": np.add, "sub": np.subtract, "mul": np.multiply, "div": np.divide,
        "lt": np.less, "le": np.less_equal, "gt": np.greater, "ge": np.greater_equal,
        "eq": np.equal, "ne": np.not_equal, "and": np.logical_and, "or": np.logical_or}


def _col(x):
    return x[:, None] if x.ndim == 1 else x


def _dtype(ty):
    return np.float32 if T.is_float(ty) else _DT[ty]


def evaluate_ir(root: N.Expr, inputs: dict[str, np.ndarray], params=None) -> np.ndarray:
    """Values of ``root`` for n pixels: (n,) or (n, k) arrays, like the interpreter."""
    n = len(next(iter(inputs.values())))
    value = None
    for _, value, _ in node_values(root, inputs, n, params):
        pass
    return value


def node_values(root: N.Expr, inputs: dict[str, np.ndarray], n: int, params=None):
    """(node, its values, its arguments' values) of every node of ``root``, children first."""
    params = np.zeros(0, np.float32) if params is None else np.asarray(params, np.float32)
    values: dict[int, np.ndarray] = {}
    with np.errstate(all="ignore"):
        for e in walk(root):
            args = [values[id(c)] for c in e.children()]
            values[id(e)] = _eval(e, args, inputs, params, n)
            yield e, values[id(e)], args


def _eval(e, args, inputs, params, n):
    if isinstance(e, N.Const):
        return np.full(n, e.value, _DT[e.ty])
    if isinstance(e, N.Input):
        return np.asarray(inputs[e.name], np.float32)
    if isinstance(e, N.Param):
        return np.full(n, params[e.index], np.float32)
    if isinstance(e, N.Uniform):
        value = np.asarray(e.value, _dtype(e.ty))
        return np.broadcast_to(value if T.size(e.ty) > 1 else value[0],
                               (n, T.size(e.ty)) if T.size(e.ty) > 1 else (n,)).copy()
    if isinstance(e, N.Op):
        return _op(e, args)
    if isinstance(e, N.Select):
        c, a, b = args
        return np.where(_col(c) if a.ndim == 2 else c, a, b)
    if isinstance(e, N.Swizzle):
        out = args[0][:, list(e.indices)]
        return out[:, 0] if len(e.indices) == 1 else out
    if isinstance(e, N.Construct):
        return _construct(e, args, n)
    if isinstance(e, N.Piecewise):  # computes its body (the last child)
        return args[-1]
    if isinstance(e, N.BLCall):
        from clbl.bandlimit.noise import NOISE_PRIMITIVES
        from clbl.bandlimit.primitives import PRIMITIVES

        if e.prim in NOISE_PRIMITIVES:  # (p, w, scalars...), vectors whole
            return np.asarray(NOISE_PRIMITIVES[e.prim].numpy(*args), np.float32)
        x, w = args[0], args[1]
        if x.ndim != w.ndim:
            x, w = _col(x), _col(w)
        extra = [int(a[0]) for a in args[2:]]
        return np.asarray(PRIMITIVES[e.prim].numpy(x.astype(np.float64), w.astype(np.float64),
                                                   *extra), np.float32)
    return _call(e, args)


def _op(e, args):
    if e.op == "neg":
        return -args[0]
    if e.op == "not":
        return ~args[0]
    a, b = args
    if a.ndim != b.ndim:
        a, b = _col(a), _col(b)
    if e.ty == "int" and e.op in ("div", "mod"):
        q = np.sign(a) * np.sign(b) * (np.abs(a) // np.maximum(np.abs(b), 1))
        return (q if e.op == "div" else a - q * b).astype(np.int32)
    return _OPS[e.op](a, b)


def _construct(e, args, n):
    if not T.is_vector(e.ty):
        x = args[0]
        if e.ty == "bool":
            return x != 0
        return np.trunc(x).astype(np.int32) if e.ty == "int" and x.dtype != np.bool_ else \
            x.astype(_dtype(e.ty))
    size = T.size(e.ty)
    if len(args) == 1 and args[0].ndim == 1:
        return np.repeat(args[0].astype(np.float32)[:, None], size, axis=1)
    return np.concatenate([_col(a.astype(np.float32)) for a in args], axis=1)[:, :size]


def _call(e, args):
    b = bi.BUILTINS[e.fn]
    if b.vector_args:  # vectors whole (component axis last), scalars as they are
        return np.asarray(b.numpy(*args), np.float32)
    if b.geometric:
        out = b.numpy(*[_col(a) for a in args])
        return out[:, 0] if out.ndim == 2 and e.ty == "float" else out
    if T.is_vector(e.ty):
        args = [_col(a) for a in args]
    return np.asarray(b.numpy(*args)).astype(_dtype(e.ty))
