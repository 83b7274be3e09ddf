"""The WGSL target: GLSL's lowering with WGSL's types, declarations, ``select`` for ``?:``,
and the parentheses WGSL requires between logical operators.

The functions are plain WGSL (WebGPU; naga and Tint accept them); temporaries are ``let``
bindings.  WGSL's ``%`` on floats truncates, so GLSL's floor-based ``mod`` is a helper declared with
the builtin (clbl.builtins).
"""

from __future__ import annotations



from clbl.codegen.ctree import CCall, CExpr, CGuard, CLoop, CStateLoop, float_literal_text, fmt
from clbl.codegen.glsl import GLSLTarget
from clbl.lang import types as T


_SCALARS = {"float": "f32", "int": "i32", "uint": "u32", "bool": "bool"}


class WGSLTarget(GLSLTarget):
    name = "wgsl"
    vector_types = {"vec2": "vec2<f32>", "vec3": "vec3<f32>", "vec4": "vec4<f32>"}

    def scalar_type(self, ty: str) -> str:
        # a component of a float vector is an f32 too (the lowering scalarizes vectors)
        return "f32" if T.is_float(ty) else _SCALARS.get(ty, ty)

    @staticmethod
    def float_literal(value: float) -> str:
        return float_literal_text(value, "bitcast<f32>(0x7fc00000u)", "bitcast<f32>(0x7f800000u)",
                                  "bitcast<f32>(0xff800000u)")

    def table_text(self, t) -> str:
        # a private variable: WGSL indexes a const array only by constant expressions
        ty = f"array<{self.scalar_type(t.ty)}, {len(t.values)}>"
        values = ", ".join(self.literal_text(v, t.ty) for v in t.values)
        return f"var<private> {t.name}: {ty} = {ty}({values});\n"

    def bitcast(self, x: CExpr, src: str, dst: str) -> CExpr:
        return CCall(f"bitcast<{self.scalar_type(dst)}>", (x,))

    def shift_amount(self, x: CExpr, ty: str, value_ty: str) -> CExpr:
        return x if ty == "uint" else CCall("u32", (x,))  # WGSL shifts by a u32

    def select(self, cond, then, otherwise, ty: str) -> CExpr:
        return CCall("select", (otherwise, then, cond))

    def decl(self, d, indent: str = "    ") -> str:
        if isinstance(d, CGuard):  # one pixel: the fallback where it needs it
            inner = [self.decl(x, indent + "    ") for x in d.body]
            return "\n".join([
                *(f"{indent}var {name}: {ty} = {fmt(init, strict=True)};"
                  for ty, name, init in d.state),
                f"{indent}if ({fmt(d.bad, strict=True)}) {{", *inner,
                *(f"{indent}    {name} = {fmt(new, strict=True)};"
                  for (_, name, _), new in zip(d.state, d.fallback)),
                f"{indent}}}"])
        if isinstance(d, CStateLoop):  # one pixel: it breaks out where it stops
            inner = [self.decl(x, indent + "    ") for x in d.body]
            k = d.counter
            return "\n".join([
                *(f"{indent}var {name}: {ty} = {fmt(init, strict=True)};"
                  for ty, name, init in d.state),
                f"{indent}for (var {k}: i32 = 0; {k} < {d.count}; {k}++) {{", *inner,
                *(f"{indent}    {name} = {fmt(new, strict=True)};"
                  for (_, name, _), new in zip(d.state, d.next)),
                f"{indent}    if ({fmt(d.stop, strict=True)}) {{", f"{indent}        break;",
                f"{indent}    }}", f"{indent}}}"])
        if isinstance(d, CLoop):
            inner = [self.decl(x, indent + "    ") for x in d.body]
            return "\n".join([f"{indent}var {d.acc}: {d.ty} = {self.literal_text(0, d.ty)};",
                              f"{indent}for (var {d.var}: i32 = {fmt(d.lo, strict=True)}; "
                              f"{d.var} <= {fmt(d.hi, strict=True)}; {d.var}++) {{", *inner,
                              f"{indent}    {d.acc} = {d.acc} + {fmt(d.value, strict=True)};",
                              f"{indent}}}"])
        return f"{indent}let {d.name}: {d.ty} = {fmt(d.value, strict=True)};"

    def function_text(self, name, params, ret_ty, decls, result) -> str:
        sig = ", ".join(f"{p}: {self.type_name(ty)}" for p, ty in params)
        body = [self.decl(d) for d in decls] + [f"    return {fmt(result, strict=True)};"]
        return (f"fn {name}({sig}) -> {self.type_name(ret_ty)} {{\n" + "\n".join(body)
                + "\n}\n")

    #: the screen-space derivatives (GLSL's dFdx, dFdy)
    derivatives = ("dpdx", "dpdy")

    def local(self, name: str, ty: str, value: str) -> str:
        return f"let {name}: {self.type_name(ty)} = {value};"

    def constant(self, name: str, ty: str, value: str) -> str:
        return f"const {name}: {self.type_name(ty)} = {value};"
