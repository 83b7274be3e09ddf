"""The HLSL target: GLSL's lowering and printer with HLSL's types, names and literals.

The functions compile as Shader Model 5+ HLSL (Unity, Unreal; fxc, dxc) and through
glslangValidator's HLSL front end (the tests).  HLSL's ``sign`` returns an int, so float signs
convert back; GLSL's floor-based ``mod`` (HLSL's ``fmod`` truncates) and the inverse hyperbolic
functions are helpers declared with their builtins (clbl.builtins).
"""

from __future__ import annotations



from clbl.codegen.ctree import CCall, CExpr, float_literal_text
from clbl.codegen.glsl import GLSLTarget




class HLSLTarget(GLSLTarget):
    name = "hlsl"
    vector_types = {"vec2": "float2", "vec3": "float3", "vec4": "float4"}

    @staticmethod
    def float_literal(value: float) -> str:
        return float_literal_text(value, "asfloat(0x7fc00000)", "asfloat(0x7f800000)",
                                  "asfloat(0xff800000)")

    def table_text(self, t) -> str:
        values = ", ".join(self.literal_text(v, t.ty) for v in t.values)
        # static, not static const: a const array indexed at run time is copied to a local array
        # per lookup in the SPIR-V (glslang), which Mesa compiled for minutes
        return f"static {self.scalar_type(t.ty)} {t.name}[{len(t.values)}] = {{{values}}};\n"

    bitcasts = {("float", "uint"): "asuint", ("float", "int"): "asint",
                ("uint", "float"): "asfloat", ("int", "float"): "asfloat"}

    def call(self, fn: str, args: list[CExpr], ty: str) -> CExpr:
        value = super().call(fn, args, ty)
        return CCall("float", (value,)) if fn == "sign" and ty == "float" else value

    #: the screen-space derivatives (GLSL's dFdx, dFdy)
    derivatives = ("ddx", "ddy")

    def constant(self, name: str, ty: str, value: str) -> str:
        return f"static const {self.type_name(ty)} {name} = {value};"
