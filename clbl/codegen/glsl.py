"""The GLSL target: the same lowering and C-family printer as OpenCL, with
GLSL's types, literals, operators and builtin names.

The emitted function works in ``#version 330 core`` and ``#version 300 es``:
no implicit int→float conversions (the IR converts explicitly), no ``f``
suffixes, real ``bool`` with ``&&``/``||``, and temporaries without ``const``
(GLSL's const needs constant expressions).
"""

from __future__ import annotations

from clbl.builtins import helper_source, spell
from clbl.codegen.ctree import (CBin, CCall, CCond, CExpr, CGuard, CLit, CLoop, CName, CStateLoop,
                                 float_literal_text, fmt, fmt_decl, int_text)
from clbl.codegen.functions import (function_source, library_source, noise_functions,
                                    primitive_functions)
from clbl.codegen.lower import _C_OPS
from clbl.ir import nodes as N
from clbl.ir.mapper import input_names, uniforms_of
from clbl.lang import types as T
from clbl.scene import inputs

INPUT_TYPES = inputs.TYPES  # in the canonical parameter order (clbl.scene.inputs)


def float_literal(value: float) -> str:
    """A float literal in GLSL (330 and ES 300: no suffix, no INFINITY macro)."""
    return float_literal_text(value, "uintBitsToFloat(0x7fc00000u)",
                              "uintBitsToFloat(0x7f800000u)", "uintBitsToFloat(0xff800000u)")


class GLSLTarget:
    name = "glsl"
    ops = dict(_C_OPS, **{"and": "&&", "or": "||"})
    vector_types = {"vec2": "vec2", "vec3": "vec3", "vec4": "vec4"}

    def scalar_type(self, ty: str) -> str:
        return "float" if T.is_float(ty) else ty

    bitcasts = {("float", "uint"): "floatBitsToUint", ("float", "int"): "floatBitsToInt",
                ("uint", "float"): "uintBitsToFloat", ("int", "float"): "intBitsToFloat"}

    def bitcast(self, x: CExpr, src: str, dst: str) -> CExpr:
        return CCall(self.bitcasts[src, dst], (x,))

    def shift_amount(self, x: CExpr, ty: str, value_ty: str) -> CExpr:
        return x

    def type_name(self, ty: str) -> str:
        return self.vector_types.get(ty) or self.scalar_type(ty)

    #: the screen-space derivatives of a value interpolated over the primitive
    derivatives = ("dFdx", "dFdy")

    def local(self, name: str, ty: str, value: str) -> str:
        """The statement declaring the local ``name`` of IR type ``ty`` at ``value``."""
        return f"{self.type_name(ty)} {name} = {value};"

    def constant(self, name: str, ty: str, value: str) -> str:
        """The declaration of a module-scope constant."""
        return f"const {self.type_name(ty)} {name} = {value};"

    def literal(self, value, ty: str) -> CExpr:
        if ty == "float":
            return CLit(self.float_literal(float(value)))
        if ty == "bool":
            return CLit("true" if value else "false")
        if ty == "uint":
            return CLit(f"{int(value) % 2**32}u")
        return CLit(int_text(value))

    float_literal = staticmethod(float_literal)

    def input(self, name: str, ty: str) -> list[CExpr]:
        if T.size(ty) == 1:
            return [CName(name)]
        return [CName(f"{name}.{'xyzw'[i]}") for i in range(T.size(ty))]

    def uniform(self, e: N.Uniform) -> list[CExpr]:
        return self.input(e.name, e.ty)

    def param(self, index: int) -> CExpr:
        raise ValueError(f"{self.name.upper()} export needs a specialized shader (fitted widths "
                         "as constants)")

    def arg(self, x: CExpr, ty: str) -> CExpr:
        return x

    def select(self, cond, then, otherwise, ty: str) -> CExpr:
        return CCond(cond, then, otherwise)

    def convert(self, x: CExpr, src: str, dst: str) -> CExpr:
        if src == "float" and dst == "uint":  # the bits of the int it truncates to (as OpenCL)
            x = CCall(self.type_name("int"), (x,))
        return CCall(self.type_name(dst), (x,))

    def remainder(self, x: CExpr, y: CExpr) -> CExpr:
        """C's ``x % y`` of ints (the sign of x): GLSL leaves ``%`` of a negative operand
        undefined, and its division rounds towards zero."""
        return CBin("-", x, CBin("*", CBin("/", x, y), y))

    def construct(self, ty: str, parts: list[CExpr]) -> CExpr:
        return CCall(self.type_name(ty), tuple(parts))

    def table_text(self, t) -> str:
        values = ", ".join(self.literal_text(v, t.ty) for v in t.values)
        return f"const {self.scalar_type(t.ty)} {t.name}[{len(t.values)}] = " \
               f"{self.scalar_type(t.ty)}[{len(t.values)}]({values});\n"

    def call(self, fn: str, args: list[CExpr], ty: str) -> CExpr:
        return CCall(spell(fn, self.name, len(args)), tuple(args))

    def literal_text(self, value, ty: str) -> str:
        return fmt(self.literal(value, ty))

    def decl(self, d, indent: str = "    ") -> str:
        if isinstance(d, CGuard):  # one pixel: the fallback where it needs it
            inner = [self.decl(x, indent + "    ") for x in d.body]
            return "\n".join([
                *(f"{indent}{ty} {name} = {fmt(init)};" for ty, name, init in d.state),
                f"{indent}if ({fmt(d.bad)}) {{", *inner,
                *(f"{indent}    {name} = {fmt(new)};" for (_, name, _), new in zip(d.state,
                                                                                   d.fallback)),
                f"{indent}}}"])
        if isinstance(d, CStateLoop):  # one pixel: it breaks out where it stops
            inner = [self.decl(x, indent + "    ") for x in d.body]
            k = d.counter
            return "\n".join([
                *(f"{indent}{ty} {name} = {fmt(init)};" for ty, name, init in d.state),
                f"{indent}for (int {k} = 0; {k} < {d.count}; ++{k}) {{", *inner,
                *(f"{indent}    {name} = {fmt(new)};" for (_, name, _), new in zip(d.state, d.next)),
                f"{indent}    if ({fmt(d.stop)})", f"{indent}        break;", f"{indent}}}"])
        if isinstance(d, CLoop):
            inner = [self.decl(x, indent + "    ") for x in d.body]
            return "\n".join([f"{indent}{d.ty} {d.acc} = {self.literal_text(0, d.ty)};",
                              f"{indent}for (int {d.var} = {fmt(d.lo)}; {d.var} <= {fmt(d.hi)}; "
                              f"++{d.var}) {{", *inner,
                              f"{indent}    {d.acc} += {fmt(d.value)};", f"{indent}}}"])
        return fmt_decl(d, indent=indent, qualifier="")

    def function_text(self, name, params, ret_ty, decls, result) -> str:
        sig = ", ".join(f"{self.type_name(ty)} {p}" for p, ty in params)
        body = [self.decl(d) for d in decls] + [f"    return {fmt(result)};"]
        return f"{self.type_name(ret_ty)} {name}({sig})\n{{\n" + "\n".join(body) + "\n}\n"

    #: helpers the shader functions may call (GLSL has no saturate)

    @property
    def prelude(self) -> str:
        """The builtins' helpers in this language (clbl.builtins: saturate in GLSL)."""
        return helper_source(self.name)


def inputs_of(root: N.Expr) -> list[str]:
    """Inputs the shader reads, in the canonical order (uv, sigma, position, ...)."""
    used = input_names(root)
    return [name for name in INPUT_TYPES if name in used]


def entry_params(root: N.Expr) -> list[tuple[str, str]]:
    """The parameters of ``shade_bl`` as (name, type): uv and sigma always first, then the
    scene inputs it reads, then its uniforms by name."""
    scene = ["uv", "sigma"] + [i for i in inputs_of(root) if i not in ("uv", "sigma")]
    return [(i, INPUT_TYPES[i]) for i in scene] + [(u.name, u.ty) for u in uniforms_of(root)]


def entry_inputs(root: N.Expr) -> list[str]:
    """The names of ``shade_bl``'s parameters (:func:`entry_params`)."""
    return [name for name, _ in entry_params(root)]


def shade_function(root: N.Expr, target=None, name: str = "shade_bl") -> str:
    """The shader as one function of its inputs on a shading-language target."""
    target = target or GLSLTarget()
    return function_source(name, entry_params(root), root, target)


def glsl_function(root: N.Expr, name: str = "shade_bl") -> str:
    return shade_function(root, GLSLTarget(), name)


def library(root: N.Expr, name: str = "shade_bl", target=None, needs=()) -> str:
    """The function plus the library functions it uses (and nothing else); ``needs``: more
    library functions the caller's own code calls (each is emitted once)."""
    target = target or GLSLTarget()
    names = primitive_functions(root) + noise_functions(root) + list(needs)
    parts = [target.prelude]
    if names:
        parts.append(library_source(names, target))
    parts.append(shade_function(root, target, name))
    return "\n".join(parts)
