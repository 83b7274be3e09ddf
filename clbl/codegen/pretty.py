"""Readable GLSL-subset text of an IR DAG (vector types kept), for people:
``clbl bandlimit`` writes the band-limited shader this way.  Shared nodes and
calls become temporaries; formatting goes through the C-family printer."""

from __future__ import annotations

from clbl.codegen.ctree import (MAX_INLINE_DEPTH, CBin, CCall, CCond, CExpr, CLit, CName, CUn, fmt,
                                 nesting)
from clbl.codegen.glsl import GLSLTarget
from clbl.ir import loops
from clbl.ir import nodes as N
from clbl.lang import types as T
from clbl.ir.mapper import input_names, uniforms_of, use_counts, walk
from clbl.scene import inputs

# the GLSL target's operators and literals: this is its print, with vector types kept
_TARGET = GLSLTarget()
_INPUT_TYPES = inputs.TYPES


def pretty(root: N.Expr, name: str = "shade_bl", header: str = "") -> str:
    lines: list[str] = []
    text: dict[int, CExpr] = {}
    inputs = sorted(input_names(root), key=list(_INPUT_TYPES).index)
    uses_params = any(isinstance(e, N.Param) for e in walk(root))
    _emit(walk(root), use_counts(root), text, lines, "    ", [0])
    params = [f"{_INPUT_TYPES[i]} {i}" for i in inputs] + [
        f"{u.ty} {u.name}" for u in uniforms_of(root)]
    if uses_params:
        params.append("float params[]")
    head = "".join(f"// {line}\n" for line in header.splitlines())
    body = "\n".join(lines + [f"    return {fmt(text[id(root)])};"])
    return f"{head}{root.ty} {name}({', '.join(params)})\n{{\n{body}\n}}\n"


def _temp(temps: list) -> str:
    temps[0] += 1
    return f"t{temps[0] - 1}"


def _emit(order, counts, text, lines, indent: str, temps: list) -> None:
    """The text of each node of ``order`` (children first) into ``text``, temporaries into
    ``lines``; a loop's state variables, and the loop itself, too."""
    depths: dict[int, int] = {}
    for e in order:
        if id(e) in text:
            continue
        if isinstance(e, N.Loop):
            text[id(e)] = _loop(e, text, lines, indent, temps)
            continue
        if isinstance(e, N.Guard) and e.cond is not None:  # a lazy select, read as a select
            _emit(walk(e.fallback), counts, text, lines, indent, temps)
            tmp = _temp(temps)
            lines.append(f"{indent}{e.ty} {tmp} = "
                         f"{fmt(CCond(text[id(e.cond)], text[id(e.fallback)], text[id(e.value)]))};")
            text[id(e)] = CName(tmp)
            continue
        if isinstance(e, N.Guard):  # (the fallback is the source shader, in source/)
            lines.append(f"{indent}// where a component is not finite, the shader as written "
                         "(computed only there)")
            text[id(e)] = text[id(e.value)]
            continue
        if isinstance(e, N.LoopOut):
            text[id(e)] = CName(text[id(e.loop)][e.index])
            continue
        expr = _node(e, [text[id(c)] for c in e.children()])
        if not isinstance(expr, (CName, CLit)) and (
                counts.get(id(e), 0) > 1 or isinstance(e, (N.Call, N.BLCall, N.Select))
                or nesting(expr, depths) > MAX_INLINE_DEPTH):
            tmp = _temp(temps)
            lines.append(f"{indent}{e.ty} {tmp} = {fmt(expr)};")
            expr = CName(tmp)
        text[id(e)] = expr


def _loop(e: N.Loop, text, lines, indent: str, temps: list) -> list[str]:
    """``e`` as a for loop over its state variables (their names, returned)."""
    names = []
    for a in e.args[:e.states]:
        names.append(_temp(temps))
        lines.append(f"{indent}{a.ty} {names[-1]} = {fmt(text[id(a)])};")
    order = loops.body_order(e)
    inner: dict = {}
    for x in order:
        if isinstance(x, N.LoopVar) and x.owner == e.owner:
            inner[id(x)] = CName(names[x.index]) if x.index < e.states else text[id(e.args[x.index])]
    counts: dict = {}
    for x in order:
        for c in x.children():
            counts[id(c)] = counts.get(id(c), 0) + 1
    k = _temp(temps)
    lines.append(f"{indent}for (int {k} = 0; {k} < {e.count}; ++{k}) {{")
    deeper = indent + "    "
    _emit(order, counts, inner, lines, deeper, temps)
    news = []
    for x in e.next:
        news.append(_temp(temps))
        lines.append(f"{deeper}{x.ty} {news[-1]} = {fmt(inner[id(x)])};")
    lines += [f"{deeper}{n} = {m};" for n, m in zip(names, news)]
    lines += [f"{deeper}if ({fmt(inner[id(e.stop)])})", f"{deeper}    break;", f"{indent}}}"]
    return names


def _node(e, kids):
    if isinstance(e, N.Const):
        return _TARGET.literal(e.value, e.ty)
    if isinstance(e, (N.Input, N.Uniform)):
        return CName(e.name)
    if isinstance(e, N.Param):
        return CName(f"params[{e.index}]")
    if isinstance(e, N.Op):
        if e.op == "neg":
            return CUn("-", kids[0])
        if e.op == "not":
            return CUn("!", kids[0])
        if e.op == "bnot":
            return CUn("~", kids[0])
        if e.op == "bits":  # (floatBitsToUint and its kin, of a scalar or a vector)
            return _TARGET.bitcast(kids[0], T.scalar_kind(e.args[0].ty), T.scalar_kind(e.ty))
        return CBin(_TARGET.ops[e.op], kids[0], kids[1])
    if isinstance(e, N.Select):
        return CCond(*kids)
    if isinstance(e, N.Piecewise):  # computes its body
        return kids[-1]
    if isinstance(e, N.Swizzle):
        base = fmt(kids[0]) if isinstance(kids[0], CName) else f"({fmt(kids[0])})"
        return CName(base + "." + "".join("xyzw"[i] for i in e.indices))
    if isinstance(e, N.Construct):
        return CCall(e.ty, tuple(kids))
    if isinstance(e, N.BLCall):
        return CCall(e.prim, tuple(kids))
    return CCall(e.fn, tuple(kids))
