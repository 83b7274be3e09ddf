"""The GLSL preprocessor (clbl.source.preprocess) against glslang's, the reference: the same
tokens out of the same source, for every directive GLSL has; GLSL's differences from C; and
errors located at the file and line the user wrote, through includes and macro expansions."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clbl.lang import parse
from clbl.source import PreprocessOptions, Version, preprocess, read_source
from clbl.source.errors import ShaderError
from clbl.source.files import from_text
from clbl.testing.tools import require_tool

GLSLANG = "glslangValidator"
_TOKEN = re.compile(r"\d+\.\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|\w+|&&|\|\||[<>=!]=|\S")


def tokens(text: str) -> list[str]:
    """The tokens of preprocessed text, directives (#version, #extension, #line) left out."""
    lines = [l for l in text.splitlines() if not l.lstrip().startswith("#")]
    return _TOKEN.findall("\n".join(lines))


def glslang_tokens(path: Path, defines=(), include_dirs=()) -> list[str]:
    require_tool(GLSLANG, "glslang-tools", "glslang is the reference preprocessor")
    args = [GLSLANG, "-E", "-S", "frag"] + [f"-D{d}" for d in defines]
    args += [f"-I{d}" for d in include_dirs]
    proc = subprocess.run(args + [str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return tokens(proc.stdout)


def ours(path: Path, defines=(), include_dirs=(), version=Version()) -> list[str]:
    macros = dict(d.split("=", 1) if "=" in d else (d, "1") for d in defines)
    pre = preprocess(read_source(path), PreprocessOptions(macros, tuple(include_dirs), version),
                     path)
    return tokens(pre.text)


VERSIONS = ["#version 300 es\nprecision highp float;\n", "#version 330\n", "#version 100\n"]

CASES = {
    "object-like": "#define SCALE 10.0\n#define OFFSET (SCALE * 0.5)\nfloat f = SCALE + OFFSET;\n",
    "function-like": "#define SQ(x) ((x) * (x))\n#define MAD(a, b, c) ((a) * (b) + (c))\n"
                     "float f = SQ(1.0 + 2.0) + MAD(SQ(2.0), 3.0, (4.0, 5.0).x);\n",
    "nested-parens": "#define F(a, b) (a - b)\nfloat f = F((1.0, 2.0).y, min(3.0, 4.0));\n",
    "multi-line": "#define LONG(x) \\\n    (x + \\\n     1.0)\nfloat f = LONG(2.0);\n",
    "undef": "#define A 1.0\nfloat f = A;\n#undef A\n#define A 2.0\nfloat g = A;\n",
    "paste": "#define CAT(a, b) a##b\n#define VAR(n) v_##n\nfloat CAT(my, var) = 1.0;\n"
             "float VAR(3) = CAT(my, var);\n",
    "if-elif-else": "#define Q 2\n#if Q == 1\nfloat a = 1.0;\n#elif Q == 2 && defined(Q)\n"
                    "float a = 2.0;\n#else\nfloat a = 3.0;\n#endif\n",
    "arithmetic": "#define N 3\n#if (N + 2) * 3 > 14 && !defined(M) || 0\nfloat a = 1.0;\n"
                  "#endif\n#if (7 / 2 == 3) && (7 % 4 == 3) && (1 << 3 == 8) && (~0 == -1)\n"
                  "float b = 2.0;\n#endif\n",
    "ifdef-ifndef": "#ifdef GL_ES\nfloat es = 1.0;\n#endif\n#ifndef NOPE\nfloat no = 2.0;\n"
                    "#else\nfloat yes = 3.0;\n#endif\n",
    "nested-if": "#define A\n#ifdef A\n#if 0\nfloat x = 0.0;\n#else\n#ifndef B\nfloat x = 1.0;\n"
                 "#endif\n#endif\n#endif\n",
    "predefined": "float v = float(__VERSION__);\nint l = __LINE__;\n",
    "rescan": "#define F(x) G(x)\n#define G(x) (x + H)\n#define H 1.0\nfloat f = F(2.0);\n",
    "self-reference": "#define X (X + 1.0)\nfloat X = 0.0;\nfloat y = X;\n",
    "function-name-alone": "#define F(x) (x)\nfloat F = 1.0;\nfloat g = F(F);\n",
    "directives-kept": "#extension GL_OES_standard_derivatives : enable\n#pragma optimize(on)\n"
                       "#line 40\nfloat f = 1.0;\n",
    "comments": "#define A 1.0 // a comment\n#define B /* in */ 2.0\n/* #define C 3.0 */\n"
                "float f = A + B; // B\n",
    "disabled-garbage": "#if 0\n#error never\n@@@ not GLSL $$$\n#unknown\n#endif\nfloat f = 1.0;\n",
    # a skipped group's #define is not carried out, so it redefines nothing
    "define-in-each-branch": "#define HQ 1\n#if HQ\n#define K 8.0\n#else\n#define K 2.0\n#endif\n"
                             "#ifdef K\n#else\n#define K 3.0\n#undef GL_ES\n#endif\nfloat f = K;\n",
}


@pytest.mark.parametrize("head", VERSIONS, ids=["300es", "330", "100"])
@pytest.mark.parametrize("name", sorted(CASES))
def test_same_tokens_as_glslang(name, head, tmp_path):
    path = tmp_path / "case.frag"
    path.write_text(head + CASES[name])
    assert ours(path) == glslang_tokens(path)


def test_defines_from_the_command_line_as_glslang_takes_them(tmp_path):
    path = tmp_path / "d.frag"
    path.write_text("#version 330\n#ifdef FAST\nfloat q = Q;\n#else\nfloat q = 0.0;\n#endif\n")
    assert ours(path, ["FAST", "Q=4.5"]) == glslang_tokens(path, ["FAST", "Q=4.5"]) == [
        "float", "q", "=", "4.5", ";"]


def test_a_default_under_ifndef_yields_to_the_command_line(tmp_path):
    """lygia's way of taking options: ``#ifndef K`` / ``#define K default`` / ``#endif``,
    with -D K=... (the skipped #define is no redefinition)."""
    path = tmp_path / "o.frag"
    path.write_text("#version 330\n#ifndef K\n#define K 4.0\n#endif\nfloat k = K;\n")
    assert ours(path, ["K=8.0"]) == glslang_tokens(path, ["K=8.0"]) == [
        "float", "k", "=", "8.0", ";"]
    assert ours(path) == glslang_tokens(path) == ["float", "k", "=", "4.0", ";"]


def test_includes_as_glslang_resolves_them(tmp_path):
    """Quoted includes next to the including file, then in the include directories; an
    include guard keeps a twice-included file once."""
    lib = tmp_path / "lib"
    (lib / "math").mkdir(parents=True)
    (lib / "math" / "const.glsl").write_text("#ifndef CONST\n#define CONST\n"
                                             "#define PI 3.14159\n#endif\n")
    (lib / "math" / "sq.glsl").write_text('#include "const.glsl"\nfloat sq(float x) '
                                          "{ return x * x * PI; }\n")
    (tmp_path / "local.glsl").write_text("float local_value = 2.0;\n")
    main = tmp_path / "main.frag"
    main.write_text("#version 330\n#extension GL_GOOGLE_include_directive : enable\n"
                    '#include "local.glsl"\n#include "math/sq.glsl"\n#include "math/const.glsl"\n'
                    "float f = sq(PI) + local_value;\n")
    assert ours(main, include_dirs=[lib]) == glslang_tokens(main, include_dirs=[lib])


# ---------------------------------------------------------------- where GLSL is not C

def _pre(text: str, **options) -> str:
    return preprocess(from_text(text, "t.frag"), PreprocessOptions(**options)).text


def test_no_trigraphs():
    """In C ??/ is a backslash, which would continue the comment over the next line."""
    assert _pre("float f = 1.0; // ??/\nfloat g = 2.0;\n").count("float") == 2


def test_an_undefined_name_in_if_is_an_error_in_es_only():
    with pytest.raises(ShaderError, match="'FOO' is not a macro"):
        _pre("#version 300 es\n#if FOO\n#endif\n")
    assert "x" in _pre("#version 330\n#if FOO\nfloat y;\n#else\nfloat x;\n#endif\n")
    # the first look at a source (before its convention is known) reads it as 0
    assert "x" in _pre("#if FOO\nfloat y;\n#else\nfloat x;\n#endif\n", lenient=True)


def test_version_sets_the_predefined_macros():
    es = _pre("#version 300 es\nint v = __VERSION__;\n#ifdef GL_ES\nint es;\n#endif\n"
              "#ifdef GL_FRAGMENT_PRECISION_HIGH\nint high;\n#endif\n")
    assert tokens(es) == ["int", "v", "=", "300", ";", "int", "es", ";", "int", "high", ";"]
    desktop = _pre("#version 450\nint v = __VERSION__;\n#ifdef GL_ES\nint es;\n#endif\n")
    assert tokens(desktop) == ["int", "v", "=", "450", ";"]
    # without #version: the convention's (PreprocessOptions.version)
    assert "330" in _pre("int v = __VERSION__;\n", version=Version(330, "core"))


def test_file_is_the_source_string_number():
    assert tokens(_pre("int f = __FILE__;\n")) == ["int", "f", "=", "0", ";"]


def test_c_only_macros_do_not_exist():
    text = _pre("#ifdef __DATE__\nint d;\n#endif\n#ifdef __COUNTER__\nint c;\n#endif\n"
                "#ifdef __PCPP__\nint p;\n#endif\nint e;\n")
    assert tokens(text) == ["int", "e", ";"]


@pytest.mark.parametrize("text, message", [
    ("#define GL_FOO 1\n", "names starting with 'GL_' are reserved"),
    ("#undef GL_ES\n", "names starting with 'GL_' are reserved"),
    ("#define __LINE__ 2\n", "is predefined"),
    ("float a;\n#version 330\n", "#version must come first"),
    ("#version 310\n", "is not a GLSL version"),
    ("#version 300\n", "is not a GLSL version"),
    ("#extension GL_OES_foo\n", "#extension takes 'name : behavior'"),
    ("#frobnicate\n", "unknown preprocessor directive #frobnicate"),
    ("#error clbl cannot draw this\n", "#error clbl cannot draw this"),
    ("#if 1\nfloat a;\n", "unterminated #if"),
    ("#endif\n", "misplaced #endif"),
    ("#define F(a, b) a\nfloat x = F(1.0);\n", "requires 2 arguments but was passed 1"),
    ("#define E(x) (1.0 x)\nfloat f = E();\n", "macro E takes 1 argument, given none"),
    ('#include "nowhere.glsl"\n', "cannot find include file 'nowhere.glsl'"),
])
def test_errors_are_located_and_say_why(text, message):
    with pytest.raises(ShaderError) as info:
        _pre(text if text.startswith("#version") else "float pad;\n" + text)
    err = info.value
    assert message.lower() in str(err).lower()
    assert err.span is not None and err.span.line >= 1 and err.span.caret()


def test_an_error_in_a_macro_expansion_points_at_the_invocation():
    source = "#define BAD(x) (x + )\nfloat shade(vec2 uv)\n{\n    return BAD(uv.x);\n}\n"
    with pytest.raises(ShaderError) as info:
        parse(source, "m.glsl")
    err = info.value
    assert (err.span.line, err.span.column) == (4, 12)
    assert err.span.source_line()[err.span.column - 1:].startswith("BAD(uv.x)")
    assert "in the expansion of macro 'BAD'" in str(err)


def test_an_error_in_a_macro_argument_points_at_the_argument():
    source = "#define TWICE(x) (2.0 * (x))\nfloat shade(vec2 uv)\n{\n    return TWICE(uv.q);\n}\n"
    from clbl.shader import from_source

    with pytest.raises(ShaderError) as info:
        from_source(source, "a.glsl")
    span = info.value.span
    assert span.line == 4 and span.source_line()[span.column - 1:].startswith("uv.q")


def test_an_error_in_an_included_file_names_that_file(tmp_path):
    (tmp_path / "helper.glsl").write_text("float helper(float x)\n{\n    return x +* 2.0;\n}\n")
    main = tmp_path / "main.glsl"
    main.write_text('#include "helper.glsl"\nfloat shade(vec2 uv) { return helper(uv.x); }\n')
    from clbl.shader import load

    with pytest.raises(ShaderError) as info:
        load(main)
    span = info.value.span
    assert Path(span.filename).name == "helper.glsl" and span.line == 3
    assert "x +* 2.0" in span.caret()


def test_include_depth_and_self_inclusion_are_refused(tmp_path):
    (tmp_path / "loop.glsl").write_text('#include "loop.glsl"\n')
    main = tmp_path / "main.glsl"
    main.write_text('#include "loop.glsl"\nfloat shade(vec2 uv) { return 1.0; }\n')
    with pytest.raises(ShaderError, match="nested more than"):
        preprocess(read_source(main), PreprocessOptions(), main)


def test_godot_res_paths_are_searched_in_the_include_directories(tmp_path):
    (tmp_path / "shaders").mkdir()
    (tmp_path / "shaders" / "lib.gdshaderinc").write_text("float lib_value = 3.0;\n")
    main = tmp_path / "main.gdshader"
    main.write_text('#include "res://shaders/lib.gdshaderinc"\nfloat x = lib_value;\n')
    pre = preprocess(read_source(main), PreprocessOptions(include_dirs=(tmp_path,)), main)
    assert tokens(pre.text) == ["float", "lib_value", "=", "3.0", ";", "float", "x", "=",
                                "lib_value", ";"]
    assert [Path(i.path).name for i in pre.includes] == ["lib.gdshaderinc"]


def test_a_vite_plugin_glsl_include_is_a_quoted_include(tmp_path):
    """three.js projects built with vite-plugin-glsl write #include './chunk.glsl'; (single
    quotes, a semicolon): it is the quoted include, searched next to the including file, and an
    error inside the chunk is located there."""
    (tmp_path / "includes").mkdir()
    (tmp_path / "includes" / "chunk.glsl").write_text("float chunk(float x) { return x; }\n")
    main = tmp_path / "main.frag"
    main.write_text("#include './includes/chunk.glsl';\nfloat y = chunk(1.0);\n")
    quoted = tmp_path / "quoted.frag"
    quoted.write_text('#include "./includes/chunk.glsl"\nfloat y = chunk(1.0);\n')
    vite = preprocess(read_source(main), PreprocessOptions(), main)
    plain = preprocess(read_source(quoted), PreprocessOptions(), quoted)
    assert tokens(vite.text) == tokens(plain.text) and "chunk" in tokens(vite.text)
    assert [Path(i.path).name for i in vite.includes] == ["chunk.glsl"]
    (tmp_path / "includes" / "chunk.glsl").write_text("#error broken chunk\n")
    with pytest.raises(ShaderError, match="broken chunk") as info:
        preprocess(read_source(main), PreprocessOptions(), main)
    assert "chunk.glsl:1" in str(info.value)


def test_a_macro_bomb_is_refused_not_expanded():
    bomb = "#define A0 x x\n" + "".join(f"#define A{i} A{i - 1} A{i - 1}\n" for i in range(1, 40))
    with pytest.raises(ShaderError, match="macro expansion grows past"):
        _pre(bomb + "float f = A39;\n")


# ---------------------------------------------------------------- fuzz

_LINES = ["#define A 1", "#define F(x) (x + A)", "#define G(a, b) a##b", "#undef A", "#if A",
          "#if defined(A) && F(2) > 1", "#ifdef F", "#ifndef B", "#elif 1", "#else", "#endif",
          "#include \"x.glsl\"", "#version 330", "#extension GL_X : enable", "#pragma x",
          "#error e", "#line 3", "#", "#define", "#if", "#define F(", "float a = F(1);",
          "float b = G(c, d);", "float c = A;", "vec2 d = F(F(2.0));", "\\", "/* open",
          "*/", "// c", "int l = __LINE__;", "#define H(x) #x", "float e = H(1);",
          "#define R R", "float r = R;", "#if 1 /", "#if (1", "#elif", "#define 3 4"]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(_LINES), max_size=14))
def test_directive_soup_raises_only_located_shader_errors(lines):
    text = "\n".join(lines) + "\nfloat shade(vec2 uv) { return 1.0; }\n"
    try:
        parse(text, "soup.glsl")
    except ShaderError as exc:
        assert exc.span is not None or exc.filename, str(exc)
        if exc.span is not None:
            assert 1 <= exc.span.line <= text.count("\n") + 1, str(exc)


def test_the_source_is_parsed_again_only_where_the_conventions_macros_change_it(monkeypatch,
                                                                                tmp_path):
    """The convention is chosen from a lenient first pass; the second, with the convention's
    version and macros, is parsed only where its text differs (a 5,000-term sum parsed twice
    took 8 of its 17 s to load)."""
    from clbl import shader as shader_module
    from clbl.ir.evaluate import evaluate_ir
    from clbl.shader import load

    parsed = []
    real = shader_module.parse_preprocessed
    monkeypatch.setattr(shader_module, "parse_preprocessed",
                        lambda pre: parsed.append(pre.text) or real(pre))
    body = ("shader_type canvas_item;\nvoid fragment() {\n"
            "#if CURRENT_RENDERER == RENDERER_MOBILE\n    COLOR.rgb = vec3(UV.x);\n#else\n"
            "    COLOR.rgb = vec3(UV.y);\n#endif\n}\n")
    plain = tmp_path / "plain.gdshader"
    plain.write_text(body.replace("CURRENT_RENDERER == RENDERER_MOBILE", "1"))
    load(plain)
    assert len(parsed) == 1
    switched = tmp_path / "switched.gdshader"
    switched.write_text(body)
    shader = load(switched)  # (lenient, the renderer macros are 0 == 0; Godot's: 2 == 1)
    assert len(parsed) == 3 and parsed[1] != parsed[2]
    branch = tmp_path / "branch.gdshader"  # (what Godot's own macros choose)
    branch.write_text(body.replace("CURRENT_RENDERER == RENDERER_MOBILE", "0"))
    uv = np.random.default_rng(0).uniform(0, 1, (64, 2)).astype(np.float32)
    np.testing.assert_array_equal(evaluate_ir(shader.root, {"uv": uv}),
                                  evaluate_ir(load(branch).root, {"uv": uv}))
