"""The GLSL target: the same lowering and C-family printer as OpenCL, with
GLSL's types, literals, operators and builtin names.

The emitted function works in ``#version 330 core`` and ``#version 300 es``:
no implicit int→float conversions (the IR converts explicitly), no ``f``
suffixes, real ``bool`` with ``&&``/``||``, and temporaries without ``const``
(GLSL's const needs constant expressions).
"""

from __future__ import annotations

import math

import numpy as np

from clbl.builtins import BUILTINS
from clbl.codegen.ctree import (CCall, CCond, CExpr, CLit, CName, float_text, fmt, fmt_decl,
                                 int_text)
from clbl.codegen.lower import _C_OPS, lower
from clbl.ir import nodes as N
from clbl.ir.mapper import walk
from clbl.lang import types as T
from clbl.scene import inputs

# Builtin -> GLSL function.  None: expanded by the lowering (geometric).
GLSL_NAMES = {
    "abs": "abs", "sign": "sign", "floor": "floor", "ceil": "ceil", "trunc": "trunc",
    "fract": "fract", "mod": "mod", "min": "min", "max": "max", "clamp": "clamp",
    "saturate": "clbl_saturate", "mix": "mix", "step": "step", "smoothstep": "smoothstep",
    "sin": "sin", "cos": "cos", "tan": "tan", "asin": "asin", "acos": "acos", "atan": "atan",
    "exp": "exp", "exp2": "exp2", "log": "log", "log2": "log2", "pow": "pow", "sqrt": "sqrt",
    "inversesqrt": "inversesqrt", "radians": "radians", "degrees": "degrees",
    "length": None, "distance": None, "dot": None, "normalize": None, "cross": None,
    "pnoise": "clbl_pnoise", "gabor": "clbl_gabor",
}
assert set(GLSL_NAMES) == set(BUILTINS)

# HLSL's saturate has no GLSL builtin.
PRELUDE = "float clbl_saturate(float x) { return clamp(x, 0.0, 1.0); }\n"

INPUT_TYPES = inputs.TYPES  # in the canonical parameter order (clbl.scene.inputs)


def float_literal(value: float) -> str:
    """A float literal in GLSL (330 and ES 300: no suffix, no INFINITY macro)."""
    v = np.float32(value)
    if math.isnan(v):
        return "uintBitsToFloat(0x7fc00000u)"
    if math.isinf(v):
        return "uintBitsToFloat(0x7f800000u)" if v > 0 else "uintBitsToFloat(0xff800000u)"
    return float_text(v)


class GLSLTarget:
    ops = dict(_C_OPS, **{"and": "&&", "or": "||"})

    def scalar_type(self, ty: str) -> str:
        return "float" if T.is_float(ty) else ty

    def literal(self, value, ty: str) -> CExpr:
        if ty == "float":
            return CLit(float_literal(value))
        if ty == "bool":
            return CLit("true" if value else "false")
        return CLit(int_text(value))

    def input(self, name: str, ty: str) -> list[CExpr]:
        if T.size(ty) == 1:
            return [CName(name)]
        return [CName(f"{name}.{'xyzw'[i]}") for i in range(T.size(ty))]

    def param(self, index: int) -> CExpr:
        raise ValueError("GLSL export needs a specialized shader (fitted widths as constants)")

    def select(self, cond, then, otherwise, ty: str) -> CExpr:
        return CCond(cond, then, otherwise)

    def convert(self, x: CExpr, src: str, dst: str) -> CExpr:
        return CCall(dst, (x,))

    def call_prim(self, prim: str, args: list[CExpr]) -> CExpr:
        from clbl.bandlimit.glsl_primitives import glsl_name

        return CCall(glsl_name(prim), tuple(args))

    def call(self, fn: str, args: list[CExpr], ty: str) -> CExpr:
        return CCall(GLSL_NAMES.get(fn) or fn, tuple(args))


def inputs_of(root: N.Expr) -> list[str]:
    """Inputs the shader reads, in the canonical order (uv, sigma, position, ...)."""
    used = {e.name for e in walk(root) if isinstance(e, N.Input)}
    return [name for name in INPUT_TYPES if name in used]


def glsl_function(root: N.Expr, name: str = "shade_bl", inputs: list[str] | None = None) -> str:
    """The shader as one GLSL function of its inputs (uv and sigma always first)."""
    code = lower(root, GLSLTarget())
    inputs = inputs or ["uv", "sigma"] + [i for i in inputs_of(root) if i not in ("uv", "sigma")]
    params = ", ".join(f"{INPUT_TYPES[i]} {i}" for i in inputs)
    body = [fmt_decl(d, qualifier="") for d in code.decls]
    outs = [fmt(x) for x in code.outputs]
    if not T.is_float(root.ty):
        outs = [f"float({o})" for o in outs]
    result = outs[0] if len(outs) == 1 else f"vec{len(outs)}({', '.join(outs)})"
    ret = "float" if len(outs) == 1 else f"vec{len(outs)}"
    return f"{ret} {name}({params})\n{{\n" + "\n".join(body + [f"    return {result};"]) + "\n}\n"


def noise_glsl_files(root: N.Expr | None = None) -> list[str]:
    """glsl/noise.glsl, then the GLSL files (under kernels/glsl) of the band-limited noise
    primitives ``root`` uses, each once (pnoise: bl_common.glsl, bl_pnoise.glsl)."""
    from clbl.bandlimit.noise import NOISE_PRIMITIVES

    files = ["noise.glsl"]
    used = set() if root is None else {e.prim for e in walk(root) if isinstance(e, N.BLCall)}
    for prim in sorted(used & set(NOISE_PRIMITIVES)):
        files += [f for f in NOISE_PRIMITIVES[prim].glsl_files if f not in files]
    return files


def noise_source(root: N.Expr | None = None) -> str:
    """The permutation table (from clbl.noise), kernels/glsl/noise.glsl and the noise
    primitive files ``root`` needs."""
    from clbl.bandlimit.glsl_primitives import GLSL_DIR
    from clbl.noise import glsl_table

    return glsl_table() + "\n".join((GLSL_DIR / f).read_text() for f in noise_glsl_files(root))


def library(root: N.Expr, name: str = "shade_bl") -> str:
    """The function plus the band-limited primitives it uses (and nothing else)."""
    from clbl.bandlimit.noise import NOISE_PRIMITIVES
    from clbl.codegen.opencl import uses_noise

    every = {e.prim for e in walk(root) if isinstance(e, N.BLCall)}
    prims = sorted(every - set(NOISE_PRIMITIVES))
    parts = [PRELUDE]
    included = []
    if uses_noise(root):
        parts.append(noise_source(root))
        included = noise_glsl_files(root)
    if prims:
        from clbl.bandlimit.glsl_primitives import GLSL_DIR, glsl_files

        parts += [(GLSL_DIR / f).read_text() for f in glsl_files(prims) if f not in included]
    parts.append(glsl_function(root, name))
    return "\n".join(parts)
