"""The C-family tree the lowering produces, and its printer.

The printer only formats: precedence decides parentheses, nothing else is
decided here.  OpenCL C and GLSL share it.
"""

from __future__ import annotations

from dataclasses import dataclass

# C precedence, higher binds tighter.
PREC = {"?:": 3, "||": 4, "&&": 5, "|": 6, "^": 7, "&": 8, "==": 9, "!=": 9, "<": 10, "<=": 10,
        ">": 10, ">=": 10, "<<": 11, ">>": 11, "+": 12, "-": 12, "*": 13, "/": 13, "%": 13}
UNARY_PREC = 14
ATOM_PREC = 16


def int_text(value: int) -> str:
    """An int32 literal in C and GLSL: -2147483648 is spelled (-2147483647 - 1), since the
    literal 2147483648 is no int (a long in OpenCL C, out of range in GLSL)."""
    value = int(value)
    return "(-2147483647 - 1)" if value == -2**31 else str(value)


def float_text(value: float) -> str:
    """The shortest decimal text that reads back as the same float32 (finite values);
    each target adds its suffix and spells infinities and NaN its own way."""
    import numpy as np

    v = np.float32(value)
    text = np.format_float_scientific(v, unique=True, trim="0") if v != 0 and not (
        1e-4 <= abs(v) < 1e7) else np.format_float_positional(v, unique=True, trim="0")
    if "." not in text and "e" not in text:
        text += ".0"
    return text.replace(".e", ".0e")


def float_literal_text(value: float, nan: str, inf: str, neg_inf: str, suffix: str = "") -> str:
    """A float32 literal: finite values by :func:`float_text` plus ``suffix``, NaN and the
    infinities as the target spells them (no target has literals for them)."""
    import math

    import numpy as np

    v = np.float32(value)
    if math.isnan(v):
        return nan
    if math.isinf(v):
        return inf if v > 0 else neg_inf
    return float_text(float(v)) + suffix


class CExpr:
    """Base of C expressions."""


@dataclass(frozen=True)
class CName(CExpr):
    name: str


@dataclass(frozen=True)
class CLit(CExpr):
    text: str


@dataclass(frozen=True)
class CBin(CExpr):
    op: str
    left: CExpr
    right: CExpr


@dataclass(frozen=True)
class CUn(CExpr):
    op: str
    operand: CExpr


@dataclass(frozen=True)
class CCall(CExpr):
    fn: str
    args: tuple[CExpr, ...]


@dataclass(frozen=True)
class CIndex(CExpr):
    """``name[index]``."""

    name: str
    index: CExpr


@dataclass(frozen=True)
class CCast(CExpr):
    ty: str
    operand: CExpr


@dataclass(frozen=True)
class CCond(CExpr):
    cond: CExpr
    then: CExpr
    otherwise: CExpr


@dataclass(frozen=True)
class CLoop:
    """``acc = Σ value`` for the int ``var`` = lo..hi: ``body`` (declarations) and ``value`` are
    evaluated per iteration; ``acc`` (of type ``ty``) is declared before the loop."""

    var: str
    lo: CExpr
    hi: CExpr
    acc: str
    ty: str
    body: list
    value: CExpr


@dataclass(frozen=True)
class CStateLoop:
    """A loop that stays a loop (clbl.ir.nodes.Loop): ``state`` (type, name, initial value)
    declared before it, mutable; ``count`` iterations of ``body`` (declarations), then each
    state variable takes its ``next`` value (names ``body`` declared) and a pixel where
    ``stop`` holds leaves the loop with that state.  ``counter`` names the iteration counter
    (and, where a target needs one, the running mask, ``counter`` + "_run")."""

    count: int
    state: tuple
    body: list
    next: tuple
    stop: CExpr
    counter: str


@dataclass(frozen=True)
class CGuard:
    """``state`` (type, name, value) declared mutable; where ``bad`` holds (a bool per lane),
    ``body`` (declarations) runs and each state variable takes its ``fallback`` value."""

    state: tuple
    bad: CExpr
    body: list
    fallback: tuple


@dataclass(frozen=True)
class CDecl:
    """``const TYPE NAME = VALUE;`` — every temporary is assigned once."""

    ty: str
    name: str
    value: CExpr
    comment: str = ""


def precedence(e: CExpr) -> int:
    if isinstance(e, CBin):
        return PREC[e.op]
    if isinstance(e, CCond):
        return PREC["?:"]
    if isinstance(e, (CUn, CCast)):
        return UNARY_PREC
    return ATOM_PREC


#: the deepest expression a printer inlines: deeper ones become temporaries (the printers
#: recurse, and so do the target compilers)
MAX_INLINE_DEPTH = 8


def nesting(e: CExpr, known: dict[int, int]) -> int:
    """The depth of ``e`` (a name or literal: 0), its operands' depths read from ``known``
    (built operand first, as the printers build it) and its own written there."""
    kids = [getattr(e, a) for a in ("left", "right", "operand", "cond", "then", "otherwise",
                                     "index") if hasattr(e, a)]
    kids += list(getattr(e, "args", ()))
    depth = 1 + max((known.get(id(k), 0) for k in kids), default=-1)
    known[id(e)] = depth
    return depth


#: operators WGSL will not mix with another binary operator without parentheses
_STRICT_OPS = {"&&", "||", "&", "|", "^", "<<", ">>"}


def fmt(e: CExpr, strict: bool = False) -> str:
    """Format an expression with the parentheses its precedence needs; ``strict`` adds those
    WGSL requires around a binary operand of a logical or bitwise operator."""
    if isinstance(e, (CName, CLit)):
        return e.name if isinstance(e, CName) else e.text
    if isinstance(e, CCall):
        return f"{e.fn}({', '.join(fmt(a, strict) for a in e.args)})"
    if isinstance(e, CIndex):
        return f"{e.name}[{fmt(e.index, strict)}]"
    if isinstance(e, CCast):
        return f"({e.ty}){_wrap(e.operand, UNARY_PREC + 1, strict)}"
    if isinstance(e, CUn):
        inner = _wrap(e.operand, UNARY_PREC, strict)
        # "- -x" must not print as "--x"
        return f"{e.op} {inner}" if inner.startswith(e.op) else f"{e.op}{inner}"
    if isinstance(e, CCond):
        p = PREC["?:"]
        return (f"{_wrap(e.cond, p + 1, strict)} ? {_wrap(e.then, p, strict)} : "
                f"{_wrap(e.otherwise, p, strict)}")
    if not isinstance(e, CBin):
        raise TypeError(f"not a C expression: {e!r}")
    p = PREC[e.op]
    if strict and e.op in _STRICT_OPS:
        sides = [fmt(x, strict) if not isinstance(x, CBin) or x.op == e.op and x is e.left
                 else f"({fmt(x, strict)})" for x in (e.left, e.right)]
        return f"{sides[0]} {e.op} {sides[1]}"
    # left-associative: the right operand needs parentheses at equal precedence
    return f"{_wrap(e.left, p, strict)} {e.op} {_wrap(e.right, p + 1, strict)}"


def _wrap(e: CExpr, min_prec: int, strict: bool = False) -> str:
    text = fmt(e, strict)
    return f"({text})" if precedence(e) < min_prec else text


def fmt_decl(d: CDecl, indent: str = "    ", qualifier: str = "const ") -> str:
    comment = f"  /* {d.comment} */" if d.comment else ""
    return f"{indent}{qualifier}{d.ty} {d.name} = {fmt(d.value)};{comment}"
