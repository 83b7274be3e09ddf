"""numpy evaluation of an IR DAG over pixels: the oracle for transformed shaders
(the source interpreter cannot run band-limited IR).  float32 like the device;
band-limited primitives use their numpy references."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from clbl import builtins as bi
from clbl.ir import loops
from clbl.ir import nodes as N
from clbl.ir.mapper import walk
from clbl.lang import types as T

_DT = {"float": np.float32, "int": np.int32, "uint": np.uint32, "bool": np.bool_}
_OPS: dict[str, Callable[..., Any]] = {
    "add": np.add, "sub": np.subtract, "mul": np.multiply, "div": np.divide,
    "lt": np.less, "le": np.less_equal, "gt": np.greater, "ge": np.greater_equal,
    "eq": np.equal, "ne": np.not_equal, "and": np.logical_and, "or": np.logical_or,
    "band": np.bitwise_and, "bor": np.bitwise_or, "bxor": np.bitwise_xor,
    # the shift amount modulo 32, as OpenCL defines it (GLSL leaves 32 and more undefined)
    "shl": lambda a, b: np.left_shift(a, b.astype(a.dtype) & 31),
    "shr": lambda a, b: np.right_shift(a, b.astype(a.dtype) & 31)}


#: the band-limited primitives a BLCall names, by name: objects with ``numpy``, their numpy
#: reference, and ``vector_args``, whether it takes its arguments whole (the noises: p, w, then
#: scalars) rather than as (x, w, int extras...) in float64.  The layer that makes BLCall nodes
#: registers them when imported (clbl.bandlimit.primitives and clbl.bandlimit.noise): the IR
#: itself knows none of them.
BL_PRIMITIVES: dict[str, Any] = {}


def _col(x):
    return x[:, None] if x.ndim == 1 else x


def _dtype(ty):
    return np.float32 if T.is_float(ty) else _DT[ty]


def evaluate_ir(root: N.Expr, inputs: dict[str, np.ndarray], params=None,
                known: dict | None = None) -> np.ndarray:
    """Values of ``root`` for n pixels: (n,) or (n, k) arrays, like the interpreter.
    ``known``: id(node) -> values already computed on these inputs, used and filled (many
    expressions sharing nodes, evaluated one after another; the caller keeps the nodes)."""
    n = len(next(iter(inputs.values())))
    if known is not None and id(root) in known:
        return known[id(root)]
    value = None
    for _, value, _ in node_values(root, inputs, n, params, known):
        pass
    assert value is not None, "node_values yields the root last"
    return value


def node_values(root: N.Expr, inputs: dict[str, np.ndarray], n: int, params=None,
                known: dict | None = None):
    """(node, its values, its arguments' values) of every node of ``root``, children first
    (with ``known``, only those not in it)."""
    params = np.zeros(0, np.float32) if params is None else np.asarray(params, np.float32)
    values: dict[int, np.ndarray] = {} if known is None else known
    with np.errstate(all="ignore"):
        for e in walk(root, values if known is not None else ()):
            args = [values[id(c)] for c in e.children()]
            values[id(e)] = _eval(e, args, inputs, params, n, values)
            if isinstance(e, N.Loop):
                continue  # its value: the tuple of its final state, which LoopOut reads
            yield e, values[id(e)], ([] if isinstance(e, N.LoopOut) else args)


def _eval(e, args, inputs, params, n, values=None):
    """``e``'s values from its arguments'; ``values``: the nodes computed so far (a guard's
    fallback, no child, is computed from them: inside a loop's body it reads the body's
    placeholders)."""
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
    if isinstance(e, N.Loop):
        return _run_loop(e, args, inputs, params, n)
    if isinstance(e, N.LoopOut):
        return args[0][e.index]
    if isinstance(e, N.Guard):
        value = args[0]
        bad = (np.broadcast_to(np.asarray(args[1], bool), (n,)) if e.cond is not None
               else ~np.isfinite(value.reshape(n, -1)).all(axis=1))
        if not bad.any():
            return value
        fallback = np.asarray(evaluate_ir(e.fallback, inputs, params, known=values),
                              value.dtype)
        return np.where(_col(bad) if value.ndim == 2 else bad, fallback, value)
    if isinstance(e, N.Piecewise):  # computes its body (the last child)
        return args[-1]
    if isinstance(e, N.BLCall):
        prim = BL_PRIMITIVES.get(e.prim)
        if prim is None:
            raise KeyError(f"no numpy reference of the band-limited primitive {e.prim!r} is "
                           "registered (clbl.bandlimit registers its primitives when imported)")
        if prim.vector_args:  # (p, w, scalars...), vectors whole
            return np.asarray(prim.numpy(*args), np.float32)
        x, w = args[0], args[1]
        if x.ndim != w.ndim:
            x, w = _col(x), _col(w)
        extra = [int(a[0]) for a in args[2:]]
        return np.asarray(prim.numpy(x.astype(np.float64), w.astype(np.float64), *extra),
                          np.float32)
    return _call(e, args)


def _run_loop(loop: N.Loop, args, inputs, params, n) -> tuple:
    """The final state of ``loop`` (clbl.ir.nodes.Loop): a pixel that stopped keeps its own."""
    order = loops.body_order(loop)
    placeholders = loops.placeholders(loop)
    state = [np.array(a) for a in args[:loop.states]]
    invariant = args[loop.states:]
    running = np.ones(n, bool)
    for _ in range(loop.count):
        if not running.any():
            break
        values: dict[int, np.ndarray] = {}
        for var in placeholders:
            i = var.index
            values[id(var)] = state[i] if i < loop.states else invariant[i - loop.states]
        for e in order:
            if id(e) not in values:
                values[id(e)] = _eval(e, [values[id(c)] for c in e.children()], inputs,
                                      params, n, values)
        for i, x in enumerate(loop.next):
            new = np.asarray(values[id(x)], state[i].dtype)
            state[i] = np.where(_col(running) if state[i].ndim == 2 else running, new, state[i])
        running &= ~np.asarray(values[id(loop.stop)], bool)
    return tuple(state)


def _op(e, args):
    if e.op == "neg":
        return -args[0]
    if e.op in ("not", "bnot"):
        return ~args[0]
    if e.op == "bits":
        return np.ascontiguousarray(args[0]).view(_DT[e.ty])
    a, b = args
    if a.ndim != b.ndim:
        a, b = _col(a), _col(b)
    if e.ty == "int" and e.op in ("div", "mod"):
        q = np.sign(a) * np.sign(b) * (np.abs(a) // np.maximum(np.abs(b), 1))
        return (q if e.op == "div" else a - q * b).astype(np.int32)
    if e.ty == "uint" and e.op in ("div", "mod"):
        q = a // np.maximum(b, 1) * (b != 0)  # x / 0 = 0, x % 0 = x, as for int
        return (q if e.op == "div" else a - q * b).astype(np.uint32)
    return _OPS[e.op](a, b)


def to_type(x: np.ndarray, ty: str) -> np.ndarray:
    """A scalar conversion as the device makes it: float → int truncates, int ↔ uint keeps the
    bits, float → uint is the bits of the int it truncates to (negative floats are undefined in
    GLSL)."""
    if ty == "bool":
        return x != 0
    if ty in ("int", "uint") and x.dtype.kind == "f":
        x = np.trunc(x).astype(np.int32)
    if ty in ("int", "uint"):
        return x.astype(_DT[ty])  # int32 ↔ uint32 keep the bits
    return x.astype(_dtype(ty))


def _construct(e, args, n):
    if not T.is_vector(e.ty):
        x = args[0]
        if e.ty == "bool":
            return x != 0
        return to_type(x, e.ty)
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
