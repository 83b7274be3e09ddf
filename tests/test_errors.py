"""Front-end error reporting: every malformed or unsupported shader raises a located
:class:`ShaderError` (``file:line:col: kind: message``, the source line, a caret line),
never a bare Python exception; valid shaders load; user identifiers cannot leak into
the generated OpenCL.  The edge cases at the end: out-of-range constants, huge literals,
deep nesting, names that start with keywords, unused helpers, comments and line ends.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from clbl.codegen.opencl import program_source
from clbl.lang import ShaderError, parse
from clbl.source.errors import (
    ShaderNameError,
    ShaderSyntaxError,
    ShaderTypeError,
    UnsupportedError,
)
from clbl.lang.typecheck import check
from clbl.shader import from_source, load

ROOT = Path(__file__).resolve().parents[1]
SHADER_FILES = sorted((ROOT / "shaders").glob("*.glsl"))
FILENAME = "bad.glsl"

KINDS = {
    "syntax": (ShaderSyntaxError, "syntax error"),
    "type": (ShaderTypeError, "type error"),
    "name": (ShaderNameError, "name error"),
    "unsupported": (UnsupportedError, "not supported"),
    "error": (ShaderError, "error"),
}


def body(*lines: str, params: str = "vec2 uv", ret: str = "float",
         final: str = "return 0.0;") -> str:
    """An entry function around ``lines`` (each on a line of its own, from line 2)."""
    inner = "".join(f"    {line}\n" for line in lines)
    tail = f"    {final}\n" if final else ""
    return f"{ret} shade({params})\n{{\n{inner}{tail}}}\n"


@dataclass(frozen=True)
class Bad:
    """A shader that must be rejected.

    ``at`` is a substring of the source where the error must point: the error's line
    is the first line containing it (or ``line``) and its column that of ``at`` in that
    line (or ``col``; ``col=0`` skips the column check).
    """

    id: str
    source: str
    kind: str
    phrase: str
    at: str | None = None
    line: int | None = None
    col: int | None = None


def _t(id, source, kind, phrase, at=None, line=None, col=None):
    return pytest.param(Bad(id, source, kind, phrase, at, line, col), id=id)


INC = "float f(float x)\n{\n    return x * 2.0;\n}\n"

BAD = [
    # --- constructs outside the subset -----------------------------------------------------
    _t("while-without-end", body("float x = uv.x;", "while (x < 10.0) x = x * 1.5 + 0.1;"),
       "unsupported", "this while loop", at="while"),
    _t("while-condition-with-effects", "float g = 0.0;\nbool more() { g += 1.0; return g < 3.0; }\n"
       + body("while (more()) {}"), "unsupported",
       "calling it in a while condition is not supported", at="more()) {}"),
    _t("assign-to-a-value", body("float x;", "x = (sin(uv.x) = 2.0);"), "syntax",
       "only a variable, or an element, member or swizzle of one, can be assigned to",
       at="sin(uv.x) ="),
    _t("assign-in-a-branch", body("float x = 0.0;", "float y = uv.x > 0.5 ? (x = 1.0) : 0.0;"),
       "unsupported", "an assignment in a branch of ?: is not supported", at="x = 1.0"),
    _t("continue-in-a-switch", "float shade(vec2 uv)\n{\n    float v = 0.0;\n    for (int i = 0; "
       "i < 2; i++) {\n        switch (i) {\n        case 0: continue;\n        }\n        v += 1.0;"
       "\n    }\n    return v;\n}\n", "unsupported",
       "'continue' inside a switch is not supported", at="continue;"),
    _t("switch-on-a-float", body("switch (uv.x) { case 1: break; }"), "type",
       "a switch selects on an int or uint, not float", at="uv.x)"),
    _t("switch-with-two-defaults", body("switch (int(uv.x)) { default: break; default: break; }"),
       "syntax", "a switch has at most one default label", at="default: break; }"),
    _t("case-not-constant", body("int k = 1;", "switch (k) { case k: break; }"), "unsupported",
       "constant", at="k: break"),
    _t("break-outside-a-loop", body("if (uv.x > 0.5) break;"), "type", "'break' outside a loop",
       at="break"),
    _t("continue-in-a-helper-called-from-a-loop", "float f(float x) { continue; return x; }\n" +
       body("for (int i = 0; i < 2; i++) f(1.0);"), "type", "'continue' outside a loop",
       at="continue"),
    _t("discard", body("discard;"), "unsupported", "'discard' is not supported", at="discard"),
    _t("struct-uniform", "struct S { float a; };\nuniform S s;\n" + body(), "unsupported",
       "uniform S 's': a uniform, input or output must be a scalar or a vector", at="s;"),
    _t("godot-vertex-varying", "shader_type spatial;\nvarying vec3 p;\nvoid vertex() {\n"
       "    p = VERTEX;\n}\nvoid fragment() {\n    ALBEDO = vec3(fract(p.x));\n}\n",
       "unsupported", "vertex() sets the varying 'p': clbl runs a Godot shader's fragment() "
       "alone", at="void vertex"),
    _t("sampler2D", "float shade(vec2 uv, sampler2D tex)\n{\n    return 1.0;\n}\n",
       "unsupported", "textures are not supported", at="sampler2D"),
    _t("texture-call", body("vec4 c = texture(uv, uv);"), "unsupported",
       "texture(): textures are not supported", at="texture("),
    _t("sampler-read", "uniform sampler2D tex;\n" + body("float k = tex.x;"), "unsupported",
       "'tex' is a sampler2D: textures are not supported", at="tex.x"),
    _t("struct-unknown-field", "struct S { float a; };\n" + body("S s = S(1.0);", "float b = s.b;"),
       "name", "struct S has no field 'b' (it has a)", at="s.b"),
    _t("struct-constructor-arity", "struct S { float a; vec2 p; };\n" + body("S s = S(1.0);"),
       "type", "S() takes 2 values, one per field, got 1", at="S(1.0)"),
    _t("struct-equality-of-two-types", "struct S { float a; };\nstruct U { float a; };\n"
       + body("bool e = S(1.0) == U(2.0);"), "type", "'==' compares values of one type",
       at="S(1.0) =="),
    _t("struct-as-a-float", "struct S { float a; };\n" + body("float f = S(1.0);"), "type",
       "cannot use a S value as float", at="S(1.0);"),
    _t("struct-twice", "struct S { float a; };\nstruct S { float b; };\n" + body(), "name",
       "struct 'S' is already defined", at="struct S { float b"),
    _t("fwidth-two-arguments", body("float d = fwidth(uv.x, uv.y);"), "type",
       "fwidth() takes one float or float vector, not (float, float)", at="fwidth("),
    _t("dFdx-of-a-bool", body("float d = dFdx(uv.x > 0.5);"), "type",
       "dFdx() takes one float or float vector, not (bool)", at="dFdx("),
    _t("index-out-of-range", body("float a = uv[2];"), "type",
       "index 2 is out of range for vec2 (0 to 1)", at="2]"),
    _t("index-not-int", body("float a = uv[0.5];"), "type", "an index must be an int, not float",
       at="0.5]"),
    _t("index-a-scalar", body("float a = uv.x[0];"), "type", "cannot index a float", at="uv.x[0]"),
    _t("array-length-not-constant", body("float a[int(uv.x)];"), "unsupported",
       "an array's length must be a constant int", at="uv.x)]"),
    _t("array-length-zero", body("float a[0];"), "syntax", "array 'a' must have a positive length",
       at="0]"),
    _t("array-constructor-count", body("float a[2] = float[2](1.0, 2.0, 3.0);"), "syntax",
       "float[2] is given 3 elements", at="float[2](1.0"),
    _t("array-arithmetic", body("float a[2] = float[](1.0, 2.0);", "float b = a * 2.0;"),
       "type", "'*' needs numbers, not float[2] and float", at="a * 2.0"),
    _t("array-uniform", "uniform float gains[3];\n" + body(), "unsupported",
       "uniform float[3] 'gains': a uniform, input or output must be a scalar or a vector",
       at="gains"),
    _t("array-of-arrays", body("float a[2][2];"), "syntax", "unexpected '['", at="[2];"),
    _t("matrix-times-wrong-vector", body("mat2 m = mat2(1.0);", "vec3 v = m * vec3(1.0);"),
       "type", "'*' cannot combine mat2 and vec3", at="m * vec3"),
    _t("matrix-components", body("mat2 m = mat2(1.0, 2.0, 3.0);"), "type",
       "mat2() needs 4 components, got 3", at="mat2(1.0"),
    _t("matrix-swizzle", body("mat2 m = mat2(1.0);", "vec2 v = m.xy;"), "type",
       "cannot swizzle a mat2", at="m.xy"),
    _t("matrix-function-types", body("mat2 m = inverse(mat3(1.0) * 2.0, 1.0);"), "type",
       "no form of inverse() takes (mat3, float)", at="inverse("),
    _t("non-square-matrix", body("mat2x3 m;"), "unsupported",
       "non-square matrices (mat2x3) are not supported", at="mat2x3"),
    _t("vector-from-matrix", body("mat2 m = mat2(1.0);", "vec4 v = vec4(m);"), "unsupported",
       "vec4() of a matrix is not supported", at="vec4(m)"),
    _t("version-late", body("float x = 1.0;", "#version 330"), "syntax",
       "#version must come first", at="#version"),
    _t("pound-mid-line", body("float x = 1.0; # 2"), "unsupported",
       "'#' starts a preprocessor directive only at the start of a line", at="# 2"),
    _t("dvec2", body("dvec2 v;"), "unsupported", "type 'dvec2' is not supported", at="dvec2"),
    _t("double", body("double d = 1.0;"), "unsupported", "double precision is not supported",
       at="double"),
    _t("uint-into-int", body("uint u = 1u;", "int v = u * 3;"), "type",
       "cannot use a uint value as int", at="u * 3"),
    _t("bits-of-a-float", body("int k = int(uv.x) & 1.5;"), "type",
       "'&' needs int or uint operands, not int and float", at="int(uv.x) & 1.5"),
    _t("shift-by-a-longer-vector", body("ivec2 a = ivec2(1);", "ivec2 b = a << ivec3(1);"),
       "type", "'<<' shifts a ivec2 by a ivec3", at="a << ivec3"),
    _t("not-of-a-float", body("float f = ~uv.x;"), "type", "'~' needs an int or uint, not float",
       at="~uv.x"),
    _t("int-vector-plus-float", body("ivec2 a = ivec2(1);", "ivec2 b = a + uv;"), "type",
       "cannot use a vec2 value as ivec2", at="a + uv"),
    _t("uint-literal-overflow", body("uint u = 4294967296u;"), "unsupported",
       "integer literal 4294967296u does not fit in a 32-bit uint", at="4294967296u"),
    _t("out-arg-not-variable", "void f(out float x)\n{\n    x = 1.0;\n}\n" + body("f(2.0);"),
       "type", "the argument of out parameter 'x' must be a variable", at="2.0);"),
    _t("out-arg-type", "void f(out float x)\n{\n    x = 1.0;\n}\n"
       + body("vec2 v;", "f(v);"), "type", "out parameter 'x' is float; the argument is vec2",
       at="v);"),
    _t("out-arg-uniform", "uniform float g = 1.0;\nvoid f(out float x)\n{\n    x = 1.0;\n}\n"
       + body("f(g);"), "type", "cannot assign to 'g': it is a uniform", at="g);"),
    _t("out-call-in-ternary", "float f(out float x)\n{\n    x = 1.0;\n    return 2.0;\n}\n"
       + body("float a;", "float b = uv.x > 0.5 ? f(a) : 0.0;"), "unsupported",
       "f() writes to variables", at="f(a)"),
    _t("void-function", "void f()\n{\n}\n" + body("float y = f();"), "type",
       "f() returns void: it has no value to use", at="f();"),
    _t("void-returns-value", "void f()\n{\n    return 1.0;\n}\n" + body(), "type",
       "a void function returns no value", at="1.0;"),
    _t("recursion-direct",
       "float f(float x)\n{\n    return f(x - 1.0);\n}\n" + body("float y = f(uv.x);"),
       "unsupported", "recursion is not supported (shade -> f -> f)", at="f(x - 1.0)"),
    _t("recursion-mutual",
       "float even(float n)\n{\n    return n < 0.5 ? 1.0 : odd(n - 1.0);\n}\n"
       "float odd(float n)\n{\n    return n < 0.5 ? 0.0 : even(n - 1.0);\n}\n"
       + body("float y = even(4.0);"),
       "unsupported", "recursion is not supported (shade -> even -> odd -> even)",
       at="even(n - 1.0)"),
    _t("recursion-entry", body("float y = shade(uv);"), "unsupported",
       "recursion is not supported", at="shade(uv)"),
    _t("string", body('float s = "a";'), "unsupported", "strings are not supported", at='"'),
    _t("int-overflow", body("int k = 2147483648;"), "unsupported",
       "integer literal 2147483648 does not fit in a 32-bit int", at="2147483648"),
    _t("hex-overflow", body("int k = 0x1FFFFFFFF;"), "unsupported",
       "does not fit in a 32-bit int", at="0x1FFFFFFFF"),
    _t("vector-equality-types", body("bool same = uv == vec3(1.0);"), "type",
       "'==' compares values of one type, not vec2 and vec3", at="uv == vec3"),
    _t("const-non-constant-local", body("const float K = uv.x;"), "unsupported",
       "a const initializer must be a constant expression", at="uv.x;"),
    _t("const-non-constant-global", INC + "const float K = f(1.0);\n" + body(), "unsupported",
       "a const initializer must be a constant expression", at="f(1.0)"),
    # --- loops --------------------------------------------------------------------------------
    _t("loop-bound-per-pixel", body("float n = uv.x * 4.0;", "for (int i = 0; i < n; i++) {}"),
       "unsupported", "this for loop is not over after 1024 iterations for every pixel",
       at="for (int i = 0; i < n"),
    # (a body may step its counter, i++ in it: tests/test_language.py; i = 2 never ends)
    _t("loop-counter-assigned", body("for (int i = 0; i < 4; i++) {", "    i = 2;", "}"),
       "unsupported", "this for loop is not over after 1024 iterations", at="for"),
    _t("loop-too-many-iterations", body("for (int i = 0; i < 100000; i++) {}"), "unsupported",
       "loop runs more than 4096 iterations", at="for"),
    _t("loop-never-ends", body("for (int i = 0; i != 5; i += 2) {}"), "unsupported",
       "more than 4096 iterations", at="for"),
    _t("loop-zero-step", body("for (int i = 0; i < 4; i += 0) {}"), "unsupported",
       "loop step must not be zero", at="i += 0"),
    _t("loop-condition-never-false", body("for (int i = 0; uv.x < 4.0; i++) {}"), "unsupported",
       "this for loop is not over after 1024 iterations for every pixel", at="for (int i"),
    _t("loop-division-by-zero", body("for (int i = 0; i < 4 / 0; i++) {}"), "unsupported",
       "division by zero (loop bounds must be constant)", at="4 / 0"),
    # --- names -----------------------------------------------------------------------------
    _t("unknown-builtin", body("float y = fractal(uv.x);"), "name", "unknown function 'fractal'",
       at="fractal("),
    _t("undeclared-variable", body("float y = z * 2.0;"), "name", "undeclared variable 'z'",
       at="z * 2.0"),
    _t("undeclared-assignment", body("z = 2.0;"), "name", "undeclared variable 'z'", at="z = 2.0"),
    _t("function-as-value", body("float y = sin;"), "name", "'sin' is a function; call it with ()",
       at="sin;"),
    _t("entry-param-name", "float shade(vec2 st)\n{\n    return 1.0;\n}\n", "name",
       "entry parameter 'st' is not a scene input", at="vec2 st"),
    _t("entry-param-type", "float shade(vec3 uv)\n{\n    return 1.0;\n}\n", "type",
       "scene input 'uv' has type vec2, not vec3", at="vec3 uv"),
    _t("entry-param-type-time", "float shade(vec2 time)\n{\n    return 1.0;\n}\n", "type",
       "scene input 'time' has type float, not vec2", at="vec2 time"),
    _t("entry-returns-vec2", "vec2 shade(vec2 uv)\n{\n    return uv;\n}\n", "type",
       "must return float (grey) or vec3 (RGB), not vec2", line=1, col=1),
    _t("entry-returns-void", "void shade(vec2 uv)\n{\n}\n", "type",
       "must return float (grey) or vec3 (RGB), not void", line=1, col=1),
    _t("reserved-gl", body("float gl_Foo = 1.0;"), "name", "identifier 'gl_Foo' is reserved",
       at="gl_Foo"),
    _t("reserved-double-underscore", body("float a__b = 1.0;"), "name",
       "identifier 'a__b' is reserved", at="a__b"),
    _t("reserved-function-name", "float gl_f()\n{\n    return 1.0;\n}\n" + body(), "name",
       "identifier 'gl_f' is reserved", line=1, col=1),
    _t("redefinition-local", body("float a = 1.0;", "float a = 2.0;"), "name",
       "'a' is already declared in this scope", at="a = 2.0"),
    _t("redefinition-function", INC + INC + body(), "name", "function f(float) is defined twice",
       line=5, col=1),
    _t("redefinition-const", "const float K = 1.0;\nconst float K = 2.0;\n" + body(), "name",
       "'K' is already defined", line=2, col=13),
    _t("redefinition-builtin", "float sin(float x)\n{\n    return x;\n}\n" + body(), "name",
       "'sin' is a builtin function and cannot be redefined", line=1, col=1),
    _t("redefinition-alias", "float lerp(float a)\n{\n    return a;\n}\n" + body(), "name",
       "'lerp' is a builtin function and cannot be redefined", line=1, col=1),
    _t("call-of-a-hidden-builtin", body("float step = 0.1;", "float y = step(0.5, uv.x);"),
       "name", "'step' is a variable here", at="step(0.5"),
    # --- types -----------------------------------------------------------------------------
    _t("wrong-arg-count-builtin", body("float y = sin(uv.x, 2.0);"), "type",
       "no form of sin() takes (float, float)", at="sin("),
    _t("wrong-arg-count-user", INC + body("float y = f(1.0, 2.0);"), "type",
       "f() takes 1 arguments, got 2", at="f(1.0, 2.0)"),
    _t("vec2-plus-vec3", body("vec3 p = vec3(1.0);", "vec2 q = uv + p;"), "type",
       "'+' cannot combine vec2 and vec3", at="uv + p"),
    _t("float-to-int", body("int k = 1.5;"), "type", "cannot use a float value as int", at="1.5"),
    _t("float-to-int-assign", body("int k = 1;", "k = uv.x;"), "type",
       "cannot use a float value as int", at="uv.x;"),
    _t("compound-float-into-int", body("int k = 1;", "k *= 0.5;"), "type",
       "cannot be stored in 'k'", at="k *= 0.5"),
    _t("bool-arithmetic", body("bool b = true;", "float c = b + 1.0;"), "type",
       "'+' needs numbers, not bool and float", at="b + 1.0"),
    _t("bool-increment", body("bool b = true;", "b++;"), "type", "needs numbers", at="b++"),
    _t("not-on-float", body("bool b = !uv.x;"), "type", "'!' needs a bool, not float", at="!uv.x"),
    _t("condition-not-bool", body("if (uv.x) { }"), "type", "condition must be bool, not float",
       at="uv.x"),
    _t("ternary-branches", body("vec2 w = uv.x > 0.5 ? uv : vec3(1.0);"), "type",
       "the branches of ?: have types vec2 and vec3", at="uv.x > 0.5"),
    _t("modulo-floats", body("float m = uv.x % 2.0;"), "type", "'%' needs int or uint operands",
       at="uv.x % 2.0"),
    _t("constructor-components", body("vec4 v = vec4(uv, 1.0);"), "type",
       "vec4() needs 4 components, got 3", at="vec4(uv"),
    _t("constructor-empty", body("vec3 v = vec3();"), "type", "vec3() needs arguments",
       at="vec3()"),
    _t("cross-vec2", body("vec3 c = cross(uv, uv);"), "type",
       "no form of cross() takes (vec2, vec2)", at="cross("),
    _t("swizzle-bad-letter", body("vec2 w = uv.xq;"), "type", "invalid swizzle .xq", at="uv.xq"),
    _t("swizzle-mixed-sets", body("vec2 w = uv.xg;"), "type", "invalid swizzle .xg", at="uv.xg"),
    _t("swizzle-out-of-range", body("float z = uv.z;"), "type", ".z is out of range for vec2",
       at="uv.z"),
    _t("swizzle-too-long", body("vec4 w = uv.xyxyx;"), "type", "invalid swizzle .xyxyx",
       at="uv.xyxyx"),
    _t("swizzle-int", body("int k = 1;", "float a = k.x;"), "type", "cannot swizzle a int",
       at="k.x"),
    _t("swizzle-assign-repeated", body("vec2 w = uv;", "w.xx = vec2(1.0);"), "type",
       "swizzle .xx repeats a component and cannot be assigned", at="w.xx"),
    _t("missing-return", INC.replace("return x * 2.0;", "if (x > 0.0) return x;")
       + body("float y = f(1.0);"), "type", "function 'f' may end without returning a value",
       line=1, col=1),
    _t("missing-return-entry", "float shade(vec2 uv)\n{\n    float a = uv.x;\n}\n", "type",
       "function 'shade' may end without returning a value", line=1, col=1),
    _t("return-without-value", body(final="return;"), "type", "return needs a value of type float",
       at="return;"),
    _t("return-wrong-type", body(final="return uv;"), "type", "cannot use a vec2 value as float",
       at="uv;"),
    _t("void-variable", body("void v;"), "type", "variables cannot be void", at="v;"),
    _t("const-no-initializer-global", "const float K;\n" + body(), "type",
       "const 'K' needs an initializer", at="K;"),
    _t("const-no-initializer-local", body("const float K;"), "type",
       "const 'K' needs an initializer", at="K;"),
    _t("assign-to-const", "const float K = 1.0;\n" + body("K = 2.0;"), "type",
       "cannot assign to const 'K'", at="K = 2.0"),
    _t("duplicate-entry-param", "float shade(vec2 uv, vec2 uv)\n{\n    return 1.0;\n}\n", "type",
       "bad parameter 'uv'", at="vec2 uv)"),
    # --- syntax ----------------------------------------------------------------------------
    _t("missing-semicolon", body("float a = 1.0 float b = 2.0;"), "syntax", "unexpected 'float'",
       at="float b"),
    _t("missing-semicolon-before-return", body("float a = 1.0"), "syntax", "unexpected 'return'",
       at="return"),
    _t("unexpected-eof", "float shade(vec2 uv)\n{\n    return 1.0;\n", "syntax",
       "unexpected end of file", line=3),
    _t("unexpected-eof-expression", "float shade(vec2 uv)\n{\n    return 1.0 +", "syntax",
       "unexpected end of file", line=3),
    _t("stray-at", body("float a = 1.0 @ 2.0;"), "syntax", "unexpected character '@'", at="@"),
    _t("stray-backtick", body("float a = `1.0;"), "syntax", "unexpected character '`'", at="`"),
    _t("stray-dollar", body("float $a = 1.0;"), "syntax", "unexpected character '$'", at="$"),
    _t("stray-non-ascii", body("float a = 1.0;", "é"), "syntax", "unexpected character 'é'",
       at="é"),
    _t("stray-close-comment", body("float a = 1.0; */"), "syntax", "unexpected '*'", at="*/"),
    _t("extra-brace", body() + "}\n", "syntax", "unexpected '}'", line=5, col=1),
    _t("char-literal", body("float a = 'a';"), "syntax", "unexpected character \"'\"", at="'"),
    _t("bad-exponent", body("float a = 1.0e;"), "syntax", "unexpected 'e'", at="e;"),
    _t("prototype-mismatch", "vec2 f(float x);\nfloat f(float x)\n{\n    return x;\n}\n"
       + body(), "type", "another return type or qualifiers", line=2, col=1),
    _t("overload-twice", "float f(float x)\n{\n    return x;\n}\n"
       "float f(float y)\n{\n    return y;\n}\n" + body(), "name",
       "function f(float) is defined twice", line=5, col=1),
    _t("overload-no-form", "float f(float x)\n{\n    return x;\n}\n"
       "float f(vec2 x)\n{\n    return x.x;\n}\n" + body("float y = f(true);"), "type",
       "no form of f() takes (bool); it is f(float) or f(vec2)", at="f(true)"),
    _t("prototype-only", "float f(float x);\n" + body("float y = f(uv.x);"), "name",
       "f() is declared but never defined", at="f(uv.x)"),
    _t("swizzle-chain-assign", body("vec3 v = vec3(1.0);", "v.xy.x = 1.0;"), "unsupported",
       "a swizzle (.xy) can only come last in what is assigned", at="v.xy.x"),
]


def _expected_position(case: Bad) -> tuple[int, int | None]:
    lines = case.source.split("\n")
    if case.line is not None:
        line = case.line
    else:
        assert case.at is not None, case.id
        line = next(i + 1 for i, text in enumerate(lines) if case.at in text)
    if case.col is not None:
        return line, case.col or None
    if case.at is not None and case.at in lines[line - 1]:
        return line, lines[line - 1].index(case.at) + 1
    return line, None


def test_enough_cases():
    assert len(BAD) >= 35
    assert len({p.values[0].id for p in BAD}) == len(BAD)


@pytest.mark.parametrize("case", BAD)
def test_bad_shader_is_located(case: Bad):
    cls, kind = KINDS[case.kind]
    with pytest.raises(ShaderError) as info:
        from_source(case.source, FILENAME)
    err = info.value
    assert type(err) is cls, f"{type(err).__name__}: {err}"
    assert err.kind == kind
    line, col = _expected_position(case)
    text = str(err)
    first, *rest = text.split("\n")
    # file:line:col: kind: message
    m = re.match(r"^(?P<file>[^:]+):(?P<line>\d+):(?P<col>\d+): (?P<kind>[a-z ]+): (?P<msg>.*)$",
                 first)
    assert m, text
    assert m["file"] == FILENAME
    assert int(m["line"]) == line, text
    if col is not None:
        assert int(m["col"]) == col, text
    assert m["kind"] == kind
    assert case.phrase in m["msg"], text
    assert err.span is not None
    assert (err.span.filename, err.span.line, err.span.column) == (
        FILENAME, int(m["line"]), int(m["col"]))
    # the offending source line, then a caret under the error's column
    source_line = case.source.split("\n")[line - 1]
    assert len(rest) >= 2, text
    assert rest[0] == source_line, text
    caret = rest[1]
    assert re.fullmatch(r"[ \t]*\^~*", caret), text
    assert caret.index("^") == int(m["col"]) - 1, text
    assert caret.index("^") < max(len(source_line), 1), text


PARSE_TIME = [p for p in BAD if p.values[0].kind == "syntax"
              or p.values[0].id in ("dvec2", "int-overflow", "version")]


@pytest.mark.parametrize("case", PARSE_TIME)
def test_parse_alone_raises_the_same(case: Bad):
    """Syntax errors (and lexical unsupported words) come from parse() itself."""
    with pytest.raises(ShaderError) as info:
        parse(case.source, FILENAME)
    assert type(info.value) is KINDS[case.kind][0]


def test_error_has_note_for_unknown_function():
    with pytest.raises(ShaderNameError) as info:
        from_source(body("float y = fractal(uv.x);"), FILENAME)
    assert "note: builtins:" in str(info.value)
    assert "fract" in info.value.note and "lerp" in info.value.note


def test_check_entry_argument():
    program = parse("float main_image(vec2 uv)\n{\n    return uv.x;\n}\n", FILENAME)
    assert check(program, entry="main_image").output == "float"
    with pytest.raises(ShaderNameError, match="no entry function 'shade'"):
        check(program)


def test_tabs_keep_caret_aligned():
    source = "float shade(vec2 uv)\n{\n\tfloat y = \tz;\n\treturn y;\n}\n"
    with pytest.raises(ShaderNameError) as info:
        from_source(source, FILENAME)
    lines = str(info.value).split("\n")
    assert lines[0].startswith(f"{FILENAME}:3:13: name error: undeclared variable 'z'")
    assert lines[1] == "\tfloat y = \tz;"
    assert lines[2] == "\t          \t^"


def test_terminal_escapes_in_the_source_are_shown_escaped():
    """An OSC title (ESC ] 0 ; ... BEL) in a source line went to the terminal as it was."""
    with pytest.raises(ShaderError) as info:
        from_source("float shade(vec2 uv) {\n    return uv.x + \x1b]0;PWNED\x07 1.0;\n}\n")
    text = str(info.value)
    assert "\x1b" not in text and "\x07" not in text
    line, caret = text.splitlines()[1:3]
    assert line == "    return uv.x + \\x1b]0;PWNED\\x07 1.0;" and caret.index("^") == line.index("\\")


def test_a_float_literal_past_float32_is_a_located_warning(tmp_path):
    """1e39 became +inf and 1e-50 zero silently, with a numpy RuntimeWarning leaking."""
    import subprocess
    import sys

    path = tmp_path / "lit.glsl"
    path.write_text("float shade(vec2 uv) {\n    float x = 1e39 * uv.x;\n"
                    "    return x + 1e-50 + 3.0e38 + 1e400 * 1e-400 + 0e9;\n}\n")
    run = subprocess.run([sys.executable, "-m", "clbl.cli", "check", str(path)],
                         capture_output=True, text=True, cwd=Path(__file__).parent.parent)
    assert run.returncode == 0, run.stderr
    assert f"{path}:2:15: warning: this float literal is infinite as a float" in run.stderr
    assert f"{path}:3:16: warning: this float literal is zero as a float" in run.stderr
    assert "RuntimeWarning" not in run.stderr and ":3:24" not in run.stderr  # (3.0e38 fits)
    # past a double's range too: 1e400 is already inf, 1e-400 already 0 (0e9 is a zero)
    assert f"{path}:3:33: warning: this float literal is infinite as a float" in run.stderr
    assert f"{path}:3:41: warning: this float literal is zero as a float" in run.stderr
    assert ":3:50" not in run.stderr
    assert "the first from a constant out of float's range" in run.stderr


DEEP = {  # shapes people write long: a sum of terms, a ?: ladder, an if-else ladder
    "sum": lambda n: "return " + " + ".join(f"uv.x * {i}.0" for i in range(n)) + ";",
    "ternaries": lambda n: "return " + "".join(f"uv.x > {i}.0 ? {i}.0 : " for i in range(n))
                           + "0.0;",
    "if-else": lambda n: "".join(f"if (uv.x > {i}.0) return {i}.0; else " for i in range(n))
                         + "return 0.0;",
}


def _deep(shape: str, n: int) -> str:
    return "float shade(vec2 uv) {\n    " + DEEP[shape](n) + "\n}\n"


@pytest.mark.parametrize("shape, n", [("sum", 5000), ("ternaries", 600), ("if-else", 600)])
def test_long_chains_load_whoever_calls(shape, n):
    """A 5,000-term sum and a 600-arm ?: chain were refused as "nested too deeply", and the
    limit was the Python stack's (a 161-deep file passed in-process and failed under the CLI,
    whose click frames came first): the passes run on a stack of their own."""
    def from_deep_in_a_stack(frames: int):
        return from_deep_in_a_stack(frames - 1) if frames else from_source(_deep(shape, n))

    import sys

    assert from_source(_deep(shape, n)).root is not None
    assert from_deep_in_a_stack(sys.getrecursionlimit() - 100).root is not None


def test_syntax_past_the_limit_is_refused_located_with_the_limit_in_the_cli_too(tmp_path):
    import subprocess
    import sys

    from clbl.source.files import MAX_SYNTAX_DEPTH

    source = "float shade(vec2 uv) {\n    return " + "- " * MAX_SYNTAX_DEPTH + "uv.x;\n}\n"
    want = f"levels deep here, deeper than clbl takes ({MAX_SYNTAX_DEPTH} levels"
    with pytest.raises(UnsupportedError, match=re.escape(want)) as info:
        from_source(source, "deep.glsl")
    assert info.value.span.line == 2 and info.value.span.column > 1
    path = tmp_path / "deep.glsl"
    path.write_text(source)
    run = subprocess.run([sys.executable, "-m", "clbl.cli", "check", str(path)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode != 0 and "Traceback" not in run.stderr
    assert f"{path}:2:{info.value.span.column}: not supported: " in run.stderr and want in run.stderr
    ok = tmp_path / "sum.glsl"
    ok.write_text(_deep("sum", 5000))
    run = subprocess.run([sys.executable, "-m", "clbl.cli", "check", str(ok)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr


@pytest.mark.parametrize("shape", ["ternaries", "if-else", "calls"])
def test_front_end_work_grows_linearly_with_a_chain(shape):
    """Each ?: branch was walked again for effects at every level above it, and each nested
    call for constancy: a 600-arm chain took seconds, 3,000 arms minutes."""
    from clbl.testing.tools import python_calls

    def source(n):
        if shape == "calls":
            return "float shade(vec2 uv) {\n    return " + "sin(" * n + "uv.x" + ")" * n + ";\n}\n"
        return _deep(shape, n)

    small, _ = python_calls(lambda: from_source(source(150)))
    large, _ = python_calls(lambda: from_source(source(600)))
    assert large < 6 * small  # linear: 4x, quadratic: 16x


def test_a_while_loop_refused_after_its_iterations_costs_work_linear_in_them(monkeypatch):
    """Each iteration tested its condition from scratch through all the iterations before it:
    the refusal of a loop no pixel provably leaves took 24 s at 1,024 iterations."""
    from clbl.ir import elaborate
    from clbl.testing.tools import python_calls

    source = body("float x = uv.x;", "while (x < 10.0) x = x * 1.5 + 0.1;")

    def refused(n):
        monkeypatch.setattr(elaborate, "MAX_ITERATIONS", n)
        with pytest.raises(UnsupportedError, match=f"not over after {n} iterations"):
            from_source(source, FILENAME)

    small, _ = python_calls(lambda: refused(150))
    large, _ = python_calls(lambda: refused(600))
    assert large < 6 * small  # linear: 4x, quadratic: 16x


def test_crlf_line_endings_are_located():
    source = body("float y = z;").replace("\n", "\r\n")
    with pytest.raises(ShaderNameError) as info:
        from_source(source, FILENAME)
    lines = str(info.value).split("\n")
    assert lines[0].startswith(f"{FILENAME}:3:15:")
    assert lines[1].rstrip("\r") == "    float y = z;"


# --- valid shaders ------------------------------------------------------------------------

@pytest.mark.parametrize("path", SHADER_FILES, ids=[p.stem for p in SHADER_FILES])
def test_example_shaders_load(path):
    shader = load(path)
    assert shader.name == path.stem
    assert shader.checked.output in ("float", "vec3")
    assert shader.candidates, "every example has band-limiting candidates"
    assert "clbl_shade" in program_source(shader.root)


def test_example_shaders_exist():
    assert len(SHADER_FILES) >= 4


RICH = """\
// Every statement kind of the subset in one shader.
/* block comment
   over lines */
const float SCALE = 4.0;
const int N = 3, M = N + 1;
const vec3 TINT = vec3(0.9, 0.7, 0.4);

float band(float x, in float w)
{
    float f = frac(x * SCALE);
    if (f < w) return 1.0;
    else if (f > 1.0 - w) { return 0.5; }
    return 0.0;
}

vec3 tint(vec3 c) { return c * TINT; }

float nothing(void) { return 0.0; }

vec3 shade(vec2 uv, vec3 normal, vec3 light_dir, float time)
{
    vec3 c = vec3(0.0);
    float acc = 0.0, unused;
    int k = 0;
    ;
    for (int i = 0; i < N; i++) {
        for (float t = 0.0; t < 1.0; t += 0.5) {
            acc += band(uv.x + float(i) * 0.25 + t, 0.1);
            k++;
        }
    }
    for (int j = M; j > 0; j -= 2) acc -= 0.01;
    for (int j = 0; 4 > j; ++j) { acc *= 1.0; }
    c.rg = vec2(acc, saturate(dot(normal, light_dir)));
    c.b = lerp(0.2, 0.8, step(0.5, uv.y));
    c.zx = c.xz;
    c = tint(c);
    --k;
    k -= 1;
    k %= 1 + 0 * k > 0 ? 1 : 1;
    bool far = length(uv) > 2.0 && !(k == 0) || time < 0.0;
    if (far) {
        return c.bgr;
    } else if (uv.x < 0.0) {
        return vec3(1.0, 0.0, 0.0);
    }
    {
        float inner = 2.0;
        c /= inner;
    }
    c -= 0.1 + nothing();
    c *= vec3(1.0).rgb;
    c += abs(-1) + max(1, 2);
    uv.s = uv.t;
    float p = mix(0.0, 1.0, fract(uv.x)) + mod(uv.y, 2.0) + clamp(uv.x, 0.0, 1.0)
            + smoothstep(0.0, 1.0, uv.y) + sin(time) * cos(time) + pow(2.0, 0.5)
            + sqrt(4.0) + floor(1.5) + ceil(1.5) + sign(-2.0) + exp(0.0) + log(1.0)
            + 1e-3 + .5 + 2. + 1.0f + 0x10 + 1u;
    return far ? vec3(1.0) : clamp(c + p * 0.0, 0.0, 1.0);
}
"""


def test_feature_rich_shader_loads():
    # `k %= c ? 1 : 1` and its spelled-out form are one program
    source = RICH.replace("    k %= 1 + 0 * k > 0 ? 1 : 1;\n", "    k = k % (1 + 0 * k > 0 ? 1 : 1);\n")
    assert from_source(RICH, "rich.glsl").root == from_source(source, "rich.glsl").root
    shader = from_source(source, "rich.glsl")
    assert shader.name == "rich"
    assert shader.checked.output == "vec3"
    assert shader.checked.inputs == ("uv", "normal", "light_dir", "time")
    assert shader.channels == 3
    assert {"band", "tint", "nothing", "shade"} <= set(shader.checked.functions)
    builtins = {s.builtin for s in shader.sites.values()}
    assert {"fract", "saturate", "step"} <= builtins  # aliases resolved
    from clbl.ir.mapper import walk
    from clbl.ir.nodes import Call
    from clbl.ir.elaborate import elaborate

    # lerp -> mix (before canonical forms, which write a mix of constant ends as a + (b - a)t)
    assert "mix" in {e.fn for e in walk(elaborate(shader.checked)) if isinstance(e, Call)}
    assert "clbl_shade" in program_source(shader.root)


@pytest.mark.parametrize("source", [
    body("float y = 1.0.x;", final="return y;"),
    body("vec3 v = vec3(1.0);", "v.rgb = v.bgr;", "v.st = uv;", final="return v.r;"),
    body("float x = uv.x;", "x.x = 2.0;", final="return x;"),
    body("vec2 w = uv;", "w++;", "--w.x;", final="return w.y;"),
    body("int k = 0;", "k++; ++k; k--; --k;", final="return float(k);"),
    body("if (true) float x = 1.0; else float y = 2.0;"),
    body("for (int i = 0; i < 4; i++) float x = 1.0;"),
    body("for (float f = 0; f < 4; f++) { }"),
    body("for (int i = 0; i < 4.5; i++) { }"),
    body("for (int i = 0; i < 4; i++) { for (int i = 0; i < 2; i++) { } }"),
    body(final="return 1.0; return 2.0;"),
    body(final="return uv.x > 0.5 ? 1 : 2.0;"),
    body(final="return (((((uv.x)))));"),
    body(final="return float(bool(1.5)) + float(int(true));"),
    "float shade(void) { return 1.0; }",
    "float shade(in vec2 uv) { return uv.x; }",
    ("float shade(vec3 position, vec3 normal, vec3 light_dir, vec3 view_dir, float time, vec2 uv)"
     " { return time; }"),
    "vec3 shade(vec3 normal) { return normal; }",
    "float shade() { return 1.0 /* a */ + /* b\n c */ 2.0; } // tail",
], ids=lambda s: re.sub(r"\W+", "-", s.split("{", 1)[-1].strip())[:40])
def test_valid_corner_cases_load(source):
    shader = from_source(source, "ok.glsl")
    assert shader.checked.output in ("float", "vec3")


# --- identifiers cannot inject text into the generated code -----------------------------------

# C / OpenCL C keywords, types, qualifiers, builtins and names used by clbl's own generated
# code (lanes, harness arguments, macros).
C_NAMES = [
    "kernel", "__kernel", "select", "float16", "float4", "int8", "half", "global", "__global",
    "local", "private", "constant", "restrict", "volatile", "register", "static", "extern",
    "inline", "typedef", "sizeof", "unsigned", "signed", "long", "short", "char", "auto", "goto",
    "union", "enum", "main", "printf", "barrier", "get_global_id", "image2d_t", "sampler_t",
    "size_t", "convert_float", "as_int", "vload4", "native_sin", "M_PI", "NAN", "INFINITY",
    "define", "include", "clbl_shade", "clbl_fract", "lanef", "lanei", "CLBL_LANES", "params",
    "in", "out", "true", "false", "if", "return", "void", "const",
]
NEUTRAL = "zq_user_name"

# Templates using the name as a local, a helper function, a parameter and a global const.
TEMPLATES = {
    "local": "float shade(vec2 uv)\n{\n    float @ = uv.x * 2.0;\n    return @ + sin(@);\n}\n",
    "local-assigned": "float shade(vec2 uv)\n{\n    float @ = uv.x;\n    @ += 1.0;\n"
                      "    return @;\n}\n",
    "function": "float @(float a)\n{\n    return floor(a) * 3.0;\n}\n"
                "float shade(vec2 uv)\n{\n    return @(uv.y);\n}\n",
    "param": "float g(float @)\n{\n    return fract(@) + @;\n}\n"
             "float shade(vec2 uv)\n{\n    return g(uv.x);\n}\n",
    "global-const": "const float @ = 0.25;\nfloat shade(vec2 uv)\n{\n    return uv.x * @;\n}\n",
}


def _compile(template: str, name: str) -> str | None:
    try:
        shader = from_source(template.replace("@", name), "names.glsl")
    except ShaderError:
        return None
    return program_source(shader.root)


@pytest.mark.parametrize("where", sorted(TEMPLATES))
@pytest.mark.parametrize("name", C_NAMES)
def test_identifiers_do_not_reach_generated_code(name, where):
    template = TEMPLATES[where]
    reference = _compile(template, NEUTRAL)
    assert reference is not None
    assert NEUTRAL not in reference
    generated = _compile(template, name)
    if generated is None:
        return  # rejected with a located ShaderError: fine
    # Accepted: the generated program is exactly what a harmless name gives, so the name
    # cannot have been spliced into it.
    assert generated == reference


# --- edge cases of the front end ---------------------------------------------------------------

def _no_internal_error(source: str):
    """The front end either accepts ``source`` or raises a ShaderError; nothing else."""
    try:
        from_source(source, "edge.glsl")
    except ShaderError as err:
        assert err.span is not None, str(err)
        return err
    return None


@pytest.mark.parametrize("expr", [
    "int(1e30)", "int(1.0 / 0.0)", "int(0.0 / 0.0)", "int(3e9)", "int(-3e9)",
    "(-2147483647 - 1) / -1", "(-2147483647 - 1) % -1",
], ids=["int-of-1e30", "int-of-inf", "int-of-nan", "int-of-3e9", "int-of-minus-3e9",
        "intmin-div-minus-one", "intmin-mod-minus-one"])
def test_constant_folding_out_of_range_ints(expr):
    """Constant folding of an out-of-range int (a conversion of 1e30, inf or NaN, INT_MIN / -1)
    is a located error or a value, never Python's OverflowError or ValueError."""
    _no_internal_error(body(f"int k = {expr};", final="return float(k);"))


def test_huge_integer_literal():
    """A literal of over 4300 digits (past Python's int string-conversion limit) is a located
    "does not fit in a 32-bit int"."""
    err = _no_internal_error(body("int k = 1" + "0" * 5000 + ";"))
    assert isinstance(err, UnsupportedError) and "does not fit in a 32-bit int" in err.message


@pytest.mark.parametrize("source", [
    body(final="return " + " + ".join(["uv.x"] * 1500) + ";"),
    body(final="return " + "-" * 3000 + "uv.x;"),
    body(final="return " + "sin(" * 600 + "uv.x" + ")" * 600 + ";"),
    body("{" * 3000 + "}" * 3000),
    body("if (uv.x > 0.0) " * 600 + "return 1.0;"),
], ids=["long-sum", "many-unary-minus", "nested-calls", "nested-blocks", "nested-ifs"])
def test_deep_nesting(source):
    """Long chains and deep nesting (sums, unary minus, calls, blocks, ifs) load or are located
    errors, never a RecursionError."""
    _no_internal_error(source)


@pytest.mark.parametrize("name", ["true_color", "trueness", "falsehood", "constant", "voidness",
                                  "incase", "instruct", "indouble", "inside", "format"])
def test_names_starting_with_keywords_are_ordinary(name):
    """A name that starts with a keyword (``true_color``, ``incase``) is one identifier, not the
    keyword and a rest."""
    source = body(f"float {name} = uv.x;", f"{name} = {name} * 2.0;", final=f"return {name};")
    assert from_source(source, "names.glsl").checked.output == "float"


@pytest.mark.parametrize("name", ["true", "false", "if", "else", "for", "return", "in", "const",
                                  "void"])
def test_keywords_are_not_identifiers(name):
    """A keyword cannot be declared as a variable."""
    with pytest.raises(ShaderError):
        from_source(body(f"float {name} = 1.0;"), "kw.glsl")


@pytest.mark.parametrize("helper", [
    "float unused()\n{\n    return undeclared;\n}\n",
    "float unused()\n{\n    float a = 1.0;\n}\n",
    "void unused()\n{\n    return 1.0;\n}\n",
    "float unused(vec2 a)\n{\n    return a;\n}\n",
], ids=["undeclared", "missing-return", "void", "wrong-return-type"])
def test_unused_functions_are_checked(helper):
    """A helper the entry never calls is type-checked all the same."""
    with pytest.raises(ShaderError):
        from_source(helper + body(), "unused.glsl")


def test_function_and_const_with_the_same_name():
    """A const and a function cannot share a name."""
    with pytest.raises(ShaderNameError):
        from_source("const float K = 1.0;\nfloat K()\n{\n    return 2.0;\n}\n" + body(
            final="return K;"), "dup.glsl")


@pytest.mark.parametrize("line", [
    "float a = 1.0; /* never closed",  # '/' is the offending token
    "float a = 1.0 /* never closed",  # '/' parses as division: '*' is the offending token
    "float a = 1.0 + uv.x /* never closed",
], ids=["after-statement", "after-expression", "after-operand"])
def test_unterminated_block_comment_says_so(line):
    """An unterminated /* is reported as an unterminated comment, at the comment."""
    source = body(line, "float b = 2.0;")
    with pytest.raises(ShaderSyntaxError) as info:
        from_source(source, FILENAME)
    assert info.value.span.line == 3
    assert info.value.span.column in (line.index("/*") + 5, line.index("/*") + 6)
    assert "comment" in info.value.message, str(info.value)


@pytest.mark.parametrize("sep", ["\f", "\x0b", "\u2028", "\x1c", "\x85"],
                         ids=["form-feed", "vtab", "u2028", "fs", "nel"])
def test_unusual_line_separators_keep_the_right_source_line(sep):
    """Lines are counted at \\n only, as the parser counts them: a form feed, a vertical tab or
    U+2028 inside a line keeps the caret under the right source line."""
    source = f"float shade(vec2 uv)\n{{ // a{sep}b\n    return z;\n}}\n"
    err = _no_internal_error(source)
    assert err is not None and err.span.line == 3
    lines = str(err).split("\n")
    assert lines[1] == "    return z;", str(err)


class _Slow(Exception):
    pass


def test_nested_loops_have_a_total_unroll_budget():
    """Unrolling has a budget for the product of nested loops, not only for each loop: three
    nested 4096-iteration loops (68.7e9 bodies) are refused at once (the alarm stops a
    front end without the budget, which would run for hours)."""
    import signal

    def alarm(signum, frame):
        raise _Slow()

    source = body("float x = 0.0;", "for (int i = 0; i < 4096; i++)",
                  "    for (int j = 0; j < 4096; j++)", "        for (int k = 0; k < 4096; k++) {}")
    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, 10.0)
    try:
        with pytest.raises(UnsupportedError, match="iterations"):
            from_source(source, FILENAME)
    except _Slow:
        pytest.fail("from_source still running after 10 s: no bound on total unrolling")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def test_cr_only_line_endings():
    """Classic-Mac CR-only line endings end a // comment and count lines like \\n."""
    source = "// comment\rfloat shade(vec2 uv)\r{\r    return y;\r}\r"
    with pytest.raises(ShaderNameError) as info:
        from_source(source, FILENAME)
    assert "undeclared variable 'y'" in info.value.message
    assert info.value.span.line == 4
