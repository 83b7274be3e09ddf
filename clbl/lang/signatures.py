"""Matching builtin calls against their declared signatures (clbl.builtins).

GLSL rules: genType parameters must agree, a ``float`` parameter accepts a
float where the declaration allows broadcasting (``min(vec3, float)``), ints
convert implicitly to float, and the ``ints`` builtins also have an all-int
form returning int.
"""

from __future__ import annotations

from clbl import builtins as bi
from clbl.lang import ast
from clbl.lang import types as T
from clbl.source.errors import ShaderTypeError


def convert(expr: ast.Expr, target: str) -> ast.Expr:
    """``expr`` converted to ``target`` (int→float or int→vecN); same object if already."""
    if expr.ty == target:
        return expr
    return ast.Construct(target, (expr,), ty=target, span=expr.span)


def _integer_form(b: bi.Builtin, types: list[str]) -> str | None:
    """The result of the all-integer form (``abs(ivec2)``, ``min(uvec3, uint)``,
    ``clamp(ivec2, -1, 1)``): integers of one kind, vectors of one size, scalars broadcast
    where the float form takes a float (``F``); abs and sign have no uint form."""
    if not (b.ints and types and all(map(T.is_integer, types))):
        return None
    kinds = {T.scalar_kind(t) for t in types}
    if len(kinds) > 1 or (kinds == {"uint"} and b.name in ("abs", "sign")):
        return None
    for params, _ in b.signatures:
        if len(params) != len(types):
            continue
        gen = {t for t, p in zip(types, params) if p == "G"}
        if len(gen) == 1 and all(T.size(t) == 1 for t, p in zip(types, params) if p == "F"):
            return next(iter(gen))
    return None


def match_builtin(b: bi.Builtin, args, span):
    """Converted arguments and result type of a builtin call, or a located type error."""
    types = [a.ty for a in args]
    integer = _integer_form(b, types)
    if integer is not None:
        return args, integer
    if (b.name == "mix" and len(args) == 3 and T.is_float(types[0]) and types[0] == types[1]
            and (types[2] == "bool" if T.size(types[0]) == 1 else
                 types[2] == T.bvec_of(T.size(types[0])))):
        return args, types[0]  # mix(x, y, bvec): y where true, componentwise
    letter_type = {"F": "float", "V": "vec3", "P": "vec2"}
    for params, result in b.signatures:
        if len(params) != len(args):
            continue
        fargs = [convert(a, "float") if a.ty == "int" else a for a in args]
        gen = {a.ty for a, p in zip(fargs, params) if p == "G"}
        if len(gen) > 1 or (gen and not T.is_float(str(next(iter(gen))))):
            continue
        if all(p == "G" or letter_type[p] == a.ty for a, p in zip(fargs, params)):
            return tuple(fargs), letter_type.get(result) or next(iter(gen))
    forms = " or ".join(f"{b.name}({', '.join(_letters(p))})" for p, _ in b.signatures)
    raise ShaderTypeError(f"no form of {b.name}() takes ({', '.join(types)}); expected {forms}",
                          span)


def _letters(params: str) -> list[str]:
    return [{"G": "genType", "F": "float", "V": "vec3", "P": "vec2"}[p] for p in params]
