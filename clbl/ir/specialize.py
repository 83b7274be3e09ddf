"""Uniforms as the constants they are in a run: for the renders and export forms that draw a
shader at clbl's own values (the GL and WebGL renders of clbl's surfaces, Shadertoy's plane
demo, the compute checks), where nothing sets the uniforms from outside."""

from __future__ import annotations

from clbl.ir import nodes as N
from clbl.ir.make import const
from clbl.ir.mapper import IdentityMapper, uniforms_of
from clbl.lang import types as T


def value_node(ty: str, value: tuple) -> N.Expr:
    """The IR of a constant of type ``ty`` with components ``value``."""
    kind = "float" if T.is_float(ty) else ty
    parts = tuple(const(v, kind) for v in value)
    return parts[0] if len(parts) == 1 else N.Construct(ty, parts)


class _Fold(IdentityMapper):
    def map_Uniform(self, e):
        return value_node(e.ty, e.value)


def fold_uniforms(root: N.Expr) -> N.Expr:
    """``root`` with every uniform replaced by its value."""
    return _Fold()(root) if uniforms_of(root) else root
