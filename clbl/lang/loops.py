"""Constant-bound for loops: the counter's values, computed once at type check.

A counted loop has the shape ``for (T i = A; i OP B; i += C)`` (also ``i++``, ``i--``,
``i -= C``) with A, B, C constant (literals, consts, and arithmetic of them); clbl unrolls it,
or keeps one of many iterations as a loop (clbl.ir.loops).  Any other for loop is the while
loop it stands for (clbl.lang.typecheck).  The interpreter
and the elaborator both iterate over the values computed here, so loop
semantics live in one place.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from clbl.lang import ast
from clbl.source.errors import Span, UnsupportedError
from clbl.lang.types import to_int32

MAX_ITERATIONS = 4096
_CMP = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal,
        "!=": np.not_equal}
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "!=": "!="}


def const_scalar(e: ast.Expr, resolve: Callable[[str], ast.Expr | None],
                 what: str = "loop bounds must be constant"):
    """Value of a constant scalar expression (int or float32), or raise saying ``what``."""
    if isinstance(e, ast.Literal) and e.kind != "bool":
        return np.int32(e.value) if e.kind == "int" else np.float32(e.value)
    if isinstance(e, ast.Var):
        init = resolve(e.name)
        if init is not None:
            return const_scalar(init, resolve, what)
    if isinstance(e, ast.Unary) and e.op in "+-":
        v = const_scalar(e.operand, resolve, what)
        return -v if e.op == "-" else v
    if isinstance(e, ast.Construct) and e.type_name in ("int", "float") and len(e.args) == 1:
        v = const_scalar(e.args[0], resolve, what)
        return np.int32(to_int32(v)) if e.type_name == "int" else np.float32(v)
    if isinstance(e, ast.Binary) and e.op in "+-*/":
        a, b = const_scalar(e.left, resolve, what), const_scalar(e.right, resolve, what)
        if e.op == "/" and isinstance(a, np.integer) and isinstance(b, np.integer):
            if b == 0:
                raise UnsupportedError(f"division by zero ({what})", e.span)
            return np.int32(to_int32(int(a / b)))
        with np.errstate(all="ignore"):
            value = {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide}[e.op](a, b)
        return np.int32(to_int32(int(value))) if isinstance(value, np.integer) else value
    raise UnsupportedError(f"{what} (literals, consts and arithmetic of them)", e.span)


class NotCounted(UnsupportedError):
    """A for loop that is not a counter stepping by a constant to a constant bound: it runs
    as the while loop it is (clbl.lang.typecheck)."""


def unroll_values(counter: ast.Declare, cond: ast.Expr, step: ast.Stmt,
                  resolve: Callable[[str], ast.Expr | None], span: Span) -> tuple:
    """The counter's value at the start of each iteration; NotCounted where the loop is not of
    that form (a bound read from a uniform, a condition on more than the counter)."""
    name = counter.name
    try:
        if counter.init is None:
            raise NotCounted(f"the counter {name!r} has no initial value", span)
        start = const_scalar(counter.init, resolve)
        op, bound = _condition(cond, name, resolve)
        delta = _step(step, name, resolve)
    except NotCounted:
        raise
    except UnsupportedError as exc:
        if "must not be zero" in exc.message or "division by zero" in exc.message:
            raise
        raise NotCounted(exc.message, exc.span) from None
    if counter.type_name == "float":
        start = np.float32(start)
    values, value = [], start
    while _CMP[op](value, bound):
        values.append(value.item())
        if len(values) > MAX_ITERATIONS:
            raise UnsupportedError(f"loop runs more than {MAX_ITERATIONS} iterations (the most "
                                   "clbl runs of one loop)", span)
        value = (value + delta).astype(value.dtype)
    return tuple(values)


def _condition(cond, name, resolve):
    if isinstance(cond, ast.Binary) and cond.op in _CMP:
        if _is_counter(cond.left, name):
            return cond.op, const_scalar(cond.right, resolve)
        if _is_counter(cond.right, name):
            return _FLIP[cond.op], const_scalar(cond.left, resolve)
    raise UnsupportedError(f"loop condition must compare the counter {name!r} with a constant "
                           "bound", cond.span)


def _is_counter(e, name):
    while isinstance(e, ast.Construct) and len(e.args) == 1:  # implicit int->float
        e = e.args[0]
    return isinstance(e, ast.Var) and e.name == name


def _step(step, name, resolve):
    if isinstance(step, ast.Assign) and step.name == name and not step.fields and step.op in (
            "+=", "-="):
        delta = const_scalar(step.value, resolve)
        delta = -delta if step.op == "-=" else delta
        if delta == 0:
            raise UnsupportedError("loop step must not be zero", step.span)
        return delta
    raise UnsupportedError(f"loop step must be {name}++, {name}--, {name} += C or {name} -= C",
                           step.span)
