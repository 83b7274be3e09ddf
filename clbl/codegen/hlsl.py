"""The HLSL target: GLSL's lowering and printer with HLSL's types, names and literals.

The functions compile as Shader Model 5+ HLSL (Unity, Unreal; fxc, dxc) and through
glslangValidator's HLSL front end (the tests).  HLSL's ``sign`` returns an int, so float signs
convert back; GLSL's floor-based ``mod`` (HLSL's ``fmod`` truncates) is a prelude helper.
"""

from __future__ import annotations



from clbl.builtins import BUILTINS
from clbl.codegen.ctree import CCall, CExpr, float_literal_text
from clbl.codegen.glsl import GLSL_NAMES, GLSLTarget

#: Builtin -> HLSL function (None: expanded by the lowering)
HLSL_NAMES = dict(GLSL_NAMES, fract="frac", mix="lerp", inversesqrt="rsqrt", saturate="saturate",
                  mod="clbl_mod")
assert set(HLSL_NAMES) == set(BUILTINS)

PRELUDE = "float clbl_mod(float x, float y) { return x - y * floor(x / y); }\n"


class HLSLTarget(GLSLTarget):
    name = "hlsl"
    names = HLSL_NAMES
    vector_types = {"vec2": "float2", "vec3": "float3", "vec4": "float4"}
    prelude = PRELUDE

    @staticmethod
    def float_literal(value: float) -> str:
        return float_literal_text(value, "asfloat(0x7fc00000)", "asfloat(0x7f800000)",
                                  "asfloat(0xff800000)")

    def table_text(self, t) -> str:
        values = ", ".join(self.literal_text(v, t.ty) for v in t.values)
        # static, not static const: a const array indexed at run time is copied to a local array
        # per lookup in the SPIR-V (glslang), which Mesa compiled for minutes
        return f"static {self.scalar_type(t.ty)} {t.name}[{len(t.values)}] = {{{values}}};\n"

    def call(self, fn: str, args: list[CExpr], ty: str) -> CExpr:
        if fn == "atan" and len(args) == 2:
            return CCall("atan2", tuple(args))
        value = CCall(self.names.get(fn) or fn, tuple(args))
        return CCall("float", (value,)) if fn == "sign" and ty == "float" else value
