"""Smart constructors of IR nodes: they fold scalar constants (as the device would compute
them), simplify selects on constant conditions and swizzles of swizzles, and keep boolean
conditions plain boolean algebra.  Elaboration and every pass that builds IR use them."""

from __future__ import annotations

from typing import Any, Callable, TypeGuard, cast

import numpy as np

from clbl import builtins as bi
from clbl.ir import nodes as N
from clbl.lang import types as T
from clbl.lang.types import to_int32

_FOLD: dict[str, Callable[..., Any]] = {
    "add": np.add, "sub": np.subtract, "mul": np.multiply, "lt": np.less,
    "le": np.less_equal, "gt": np.greater, "ge": np.greater_equal, "eq": np.equal,
    "ne": np.not_equal, "and": np.logical_and, "or": np.logical_or,
    "band": np.bitwise_and, "bor": np.bitwise_or, "bxor": np.bitwise_xor,
    "shl": lambda a, b: np.left_shift(a, b & 31), "shr": lambda a, b: np.right_shift(a, b & 31)}
NP_TYPES = {"float": np.float32, "int": np.int32, "uint": np.uint32, "bool": np.bool_}


def const(value, ty: str) -> N.Const:
    """A scalar constant, rounded to its type like the device would."""
    if ty == "int":
        return N.Const(to_int32(value), ty)
    if ty == "uint":
        return N.Const(to_int32(value) % 2**32, ty)
    with np.errstate(over="ignore"):  # (a literal past float32: the type checker warns)
        return N.Const(NP_TYPES[ty](value).item(), ty)


def is_const(e: N.Expr) -> TypeGuard[N.Const]:
    return isinstance(e, N.Const)


def make_op(op: str, args: tuple, ty: str, site=None, span=None) -> N.Expr:
    """An operator node, folded when every argument is a scalar constant.  A shift's amount
    is taken modulo 32 (as OpenCL does; GLSL leaves 32 and more undefined)."""
    if op in ("shl", "shr") and not is_const(args[1]):
        amount = args[1]
        args = (args[0], make_op("band", (amount, const(31, amount.ty)), amount.ty))
    if all(map(is_const, args)):
        folded = _fold_op(op, [a.value for a in args], [a.ty for a in args], ty)
        if folded is not None:
            return folded
    if op in ("and", "or"):
        a, b = args
        for x, y in ((a, b), (b, a)):
            if is_const(x):
                return y if x.value == (op == "and") else x
    return N.Op(op, tuple(args), ty, site, span)


def _fold_op(op, values, types, ty):
    vals = [NP_TYPES[t](v) for v, t in zip(values, types)]
    with np.errstate(all="ignore"):
        if op == "neg":
            return const(-vals[0], ty)
        if op == "not":
            return const(not vals[0], ty)
        if op == "bnot":
            return const(~vals[0], ty)
        if op == "bits":  # the same 32 bits read as another type
            return const(np.asarray(vals[0]).view(NP_TYPES[ty]).item(), ty)
        if op in ("div", "mod") and ty == "uint":
            a, b = int(vals[0]), int(vals[1])
            if b == 0:
                return const(0 if op == "div" else a, ty)
            return const(a // b if op == "div" else a % b, ty)
        if op in ("shl", "shr"):
            return const(_FOLD[op](vals[0], vals[1].astype(vals[0].dtype)), ty)
        if op in ("div", "mod") and ty == "int":
            a, b = int(vals[0]), int(vals[1])
            if b == 0:
                # undefined in GLSL, and a constant 1 / 0 left in the OpenCL C fails its build;
                # fold to what the IR's numpy reference computes (ir/evaluate.py): x / 0 = 0,
                # x % 0 = x
                return const(0 if op == "div" else a, ty)
            q = abs(a) // abs(b) * (1 if (a >= 0) == (b >= 0) else -1)
            return const(q if op == "div" else a - q * b, ty)
        if op == "div":
            return const(np.divide(vals[0], vals[1]), ty)
        return const(_FOLD[op](vals[0], vals[1]), ty)


def make_select(cond: N.Expr, then: N.Expr, otherwise: N.Expr) -> N.Expr:
    if is_const(cond):
        return then if cond.value else otherwise
    if then is otherwise or then == otherwise:
        return then
    if then.ty == "bool" and (is_const(then) or is_const(otherwise)):
        # keep conditions as plain boolean algebra (early-return "done" flags):
        # c ? true : x == c || x, c ? x : false == c && x, ...
        if is_const(then):
            return make_op("or", (cond, otherwise), "bool") if then.value else make_op(
                "and", (make_op("not", (cond,), "bool"), otherwise), "bool")
        known = cast(N.Const, otherwise)  # (then is no constant here: otherwise is one)
        return make_op("and", (cond, then), "bool") if not known.value else make_op(
            "or", (make_op("not", (cond,), "bool"), then), "bool")
    return N.Select(cond, then, otherwise, then.ty)


def make_call(fn: str, args: tuple, ty: str, site=None, span=None) -> N.Expr:
    builtin = bi.BUILTINS[fn]
    folds = not (builtin.geometric or builtin.vector_args) and ty in ("float", "int")
    if folds and all(map(is_const, args)):
        with np.errstate(all="ignore"):
            value = builtin.numpy(*[NP_TYPES[a.ty](a.value) for a in args])
        return const(value, ty)
    return N.Call(fn, tuple(args), ty, site, span)


def make_convert(arg: N.Expr, ty: str) -> N.Expr:
    if arg.ty == ty:
        return arg
    if is_const(arg):
        value = arg.value
        return const(bool(value) if ty == "bool" else value, ty)
    return N.Construct(ty, (arg,))


def make_swizzle(base: N.Expr, indices: tuple[int, ...]) -> N.Expr:
    if isinstance(base, N.Swizzle):  # .xy.x == .x of the original
        return make_swizzle(base.base, tuple(base.indices[i] for i in indices))
    if indices == tuple(range(T.size(base.ty))):
        return base
    if isinstance(base, N.Construct) and len(indices) == 1 and len(base.args) == 1 and T.size(
            base.args[0].ty) == 1:
        return base.args[0]  # vec3(s).y == s
    if isinstance(base, N.Construct) and len(indices) == 1 and T.is_vector(base.ty) and sum(
            T.size(a.ty) for a in base.args) >= T.size(base.ty) and len(base.args) > 1:
        at = indices[0]  # vec4(v.xyz, a).w == a, vec4(v, a).y == v.y
        for a in base.args:
            if at < T.size(a.ty):
                return a if T.size(a.ty) == 1 else make_swizzle(a, (at,))
            at -= T.size(a.ty)
    return N.Swizzle(base, tuple(indices), T.vec_of(len(indices)))
