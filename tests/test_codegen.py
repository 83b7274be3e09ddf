"""Code generation tests: the OpenCL lowering against the numpy interpreter (the oracle).

Every comparison runs the *same* float32 inputs through ``clbl.lang.interp.evaluate`` (which
interprets the typed AST and shares no code with elaboration or lowering) and through the
generated OpenCL program's ``clbl_eval`` kernel, or through the render kernels against the
numpy scene reference.

PoCL compiles each program and kernel on first use (~0.2-1 s), so built programs are shared
through :func:`_program` and many cases are batched into one shader: the kitchen-sink shader
uses ``int(time)`` to pick one case per pixel, so each case is checked on its own pixels while a
single program holds them all; random expressions come three to a shader (a vec3 output).

Tolerances. ``+ - * /`` and ``sqrt`` are correctly rounded in numpy and on PoCL's CPU device, and
``#pragma OPENCL FP_CONTRACT OFF`` forbids fused multiply-adds, so exact arithmetic agrees bit
for bit. Transcendentals (sin, exp, log, pow, atan, ...) are not correctly rounded on either side
(OpenCL allows 3-16 ulp; both are usually within 1-2 ulp), hence ``rtol=1e-5`` (~84 ulp) with
``atol=1e-6`` for results that pass through zero.
"""

from __future__ import annotations

import functools
import os
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clbl.builtins import BUILTINS
from clbl.codegen import opencl
from clbl.codegen.opencl import program_source, shade_function
from clbl.ir import nodes as N
from clbl.ir.mapper import walk
from clbl.lang import types as T
from clbl.lang.interp import evaluate
from clbl.metrics import rmse
from clbl.render import KernelBuildError, ShaderProgram
from clbl.scene import (
    MODES, SEEDS, Camera, View, pixel_centers, pixel_sample_offsets, sample_pattern, scene_inputs,
    view_set,
)
from clbl.shader import from_source, load

ROOT = Path(__file__).resolve().parent.parent
SHADER_FILES = sorted((ROOT / "shaders").glob("*.glsl"))
GOLDEN = Path(__file__).resolve().parent / "golden" / "checker.cl"
RTOL, ATOL = 1e-5, 1e-6
SCENE_NAMES = ("uv", "position", "normal", "light_dir", "view_dir", "time")


@functools.lru_cache(maxsize=None)
def _shader(source: str):
    return from_source(source, "test.glsl")


@functools.lru_cache(maxsize=None)
def _program(source: str, lanes: int = 16) -> ShaderProgram:
    """One built program per (source, lanes) for the whole module."""
    return ShaderProgram(_shader(source).root, lanes=lanes)


@functools.lru_cache(maxsize=None)
def _file_source(path: Path) -> str:
    return path.read_text()


def _unit(a: np.ndarray) -> np.ndarray:
    return a / np.linalg.norm(a, axis=1, keepdims=True)


def _uv_samples(n: int, seed: int, span: float = 8.0) -> np.ndarray:
    """uv over several periods of both signs: random points plus an exact quarter lattice, so
    that inputs sit exactly on the discontinuities of floor/fract/step as well."""
    rng = np.random.default_rng(seed)
    lattice = rng.integers(-4 * span, 4 * span, (n // 4, 2)) / 4.0
    uv = np.concatenate([rng.uniform(-span, span, (n - len(lattice), 2)), lattice])
    return uv.astype(np.float32)


def _inputs(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "uv": _uv_samples(n, seed),
        "position": rng.uniform(-3, 3, (n, 3)).astype(np.float32),
        "normal": _unit(rng.normal(size=(n, 3))).astype(np.float32),
        "light_dir": _unit(rng.normal(size=(n, 3))).astype(np.float32),
        "view_dir": _unit(rng.normal(size=(n, 3))).astype(np.float32),
        "time": rng.uniform(0, 10, n).astype(np.float32),
    }


def _entry_inputs(shader, inputs):
    return {name: inputs[name] for name in shader.checked.inputs}


# --- every example shader -------------------------------------------------------------

@pytest.mark.parametrize("path", SHADER_FILES, ids=[p.stem for p in SHADER_FILES])
def test_example_shader_matches_interpreter(path):
    source = _file_source(path)
    shader = _shader(source)
    inputs = _entry_inputs(shader, _inputs(8192, 1))
    expected = evaluate(shader.checked, inputs)
    got = _program(source).evaluate(inputs)
    assert got.shape == expected.shape
    np.testing.assert_allclose(got, expected, rtol=RTOL, atol=ATOL, err_msg=path.name)


def test_example_shaders_exist():
    assert {p.stem for p in SHADER_FILES} >= {"checker", "circles1", "pulse", "ridges"}


# --- kitchen sink: every builtin and language feature -----------------------------------

KITCHEN_SINK = """
// int(time) selects the case; fract(time) is a free value in [0, 1).
const float K = 2.0 * 0.75;
const int N = 3;

float helper(in float a, vec2 b)
{
    if (a > 1.0) {
        return a * b.x;
    } else if (a < -1.0) {
        if (b.y > 0.0)
            return b.y;
    }
    float c = a;
    for (int i = 0; i < N; i++) {
        c = c * 0.5 + b.x;
        if (c > 2.0)
            return c;
    }
    return c - b.y;
}

vec3 tint(vec3 c, float w) { return mix(c, c.zxy, w); }

vec3 shade(vec2 uv, vec3 position, vec3 normal, vec3 light_dir, vec3 view_dir, float time)
{
    int k = int(time);
    float ft = fract(time);
    float x = uv.x;
    float y = uv.y;
    int i = int(floor(x * 3.0));
    int j = int(floor(y * 2.0));
    j = j >= 0 ? j + 1 : j;
    if (k == 0) return vec3(abs(x), sign(x), floor(x));
    if (k == 1) return vec3(ceil(x), trunc(y), fract(x));
    if (k == 2) return vec3(mod(x, K), mod(y, -0.7), mod(vec2(x, y), vec2(0.9, 1.3)).y);
    if (k == 3) return vec3(min(x, y), max(x, 0.5), clamp(x, -1.0, 2.0));
    if (k == 4) return vec3(saturate(x * 0.2), mix(x, y, ft), step(0.3, x));
    if (k == 5) return vec3(smoothstep(-1.0, 2.0, x), sin(x), cos(y));
    if (k == 6) return vec3(tan(x * 0.19), asin(x * 0.12), acos(y * 0.12));
    if (k == 7) return vec3(atan(x), atan(y, x), exp(y * 0.5));
    if (k == 8) return vec3(exp2(x * 0.5), log(abs(x) + 0.01), log2(abs(y) + 0.01));
    if (k == 9) return vec3(pow(abs(x) + 0.1, y * 0.5), sqrt(abs(x)), inversesqrt(abs(y) + 0.01));
    if (k == 10) return vec3(radians(x * 90.0), degrees(x), length(position));
    if (k == 11) return vec3(distance(position, normal), dot(light_dir, view_dir),
                             distance(uv, vec2(0.5)));
    if (k == 12) return normalize(position + vec3(0.1, -0.2, 0.3));
    if (k == 13) return cross(light_dir, view_dir);
    if (k == 14) return mix(position, normal, ft) + clamp(view_dir, -0.5, 0.5) + tint(normal, ft);
    if (k == 15) return step(0.2, position) + smoothstep(0.0, 1.0, view_dir) * 2.0
                        + min(position, 0.5);
    if (k == 16) return max(position, normal) + pow(abs(position) + 0.5, light_dir) + abs(view_dir);
    if (k == 17) return vec3(length(uv), dot(vec4(position, x), vec4(normal, y)),
                             length(normalize(uv)));
    if (k == 18) return mod(position, 0.75) + sin(position) * cos(view_dir.zxy) + sign(normal)
                        + floor(position * 2.0) - ceil(view_dir) + fract(position * 3.0);
    if (k == 19) {
        vec4 q = vec4(uv, uv.yx) * 0.5 + vec4(position, 1.0);
        vec3 s3 = q.wzy - q.rgb / (abs(q.stp) + 1.0) + -view_dir.zyx * 2.0;
        return s3 + vec3(q.x) + vec3(vec2(position), time).bgr
               + vec3(+x * x, -y, x / (y * y + 1.0));
    }
    if (k == 20) {
        vec3 v = position;
        v.xz = uv;
        v.y += x;
        v.zx *= vec2(2.0, -3.0);
        v.g -= 0.5;
        v.b /= 4.0;
        vec4 w = vec4(0.0);
        w.wy = v.xz;
        w.x = y;
        w.x++;
        w.z--;
        return v + w.xyw - w.zzz;
    }
    if (k == 21) {
        int q2 = i / j;
        int r2 = i % j;
        return vec3(float(q2), float(r2),
                    float(i * j - i + j - 7 / 2 + (-7) % 3 + -i + -(i + 2) / 3));
    }
    if (k == 22) return vec3(float(abs(i) + sign(j)), float(min(i, j) * max(i, j)),
                             float(clamp(i, -2, 3) + (i - 20) % 7));
    if (k == 23) {
        int ti = int(x * 1.7);
        bool bx = bool(floor(y));
        bool bi = bool(ti);
        float fb = float(bx);
        int ib = int(bi);
        return vec3(float(ti) + fb, float(ib) + float(int(-2.5)) + float(i),
                    float(bool(ti) && !bx) + float(int(y)) + float(bool(i) || bx));
    }
    if (k == 24) {
        float c1 = (x > y) ? x : y * 2.0;
        float c2 = (x >= 0.0 && y < 1.0) || !(x != y) ? 1.0 : -1.0;
        int c3 = (i == j) ? 1 : (i <= j ? 2 : 3);
        return vec3(c1, c2, float(c3));
    }
    if (k == 25) {
        float h = helper(x, uv) + helper(y * 0.5, vec2(y, x));
        if (x < -4.0) {
            return vec3(h, 0.0, 1.0);
        } else if (y > 3.0) {
            h = h * 2.0;
        } else {
            if (x > 5.0)
                return vec3(-h);
            h -= 1.0;
        }
        return vec3(h, x, y);
    }
    if (k == 26) {
        float acc = 0.0;
        for (int i2 = 0; i2 < 4; i2++)
            acc += sin(float(i2) * x);
        for (float f = 0.5; f < 2.0; f += 0.5)
            acc = acc * f + y;
        for (int d = 3; d > 0; d--) {
            if (x * y > float(d))
                acc -= 1.0;
            else
                acc += 0.25;
        }
        int cnt = 0;
        for (int a2 = 0; a2 < 3; a2++)
            for (int b2 = 0; b2 < 2; b2 += 1)
                cnt += a2 * b2 + (x > float(a2) ? 1 : 0);
        return vec3(acc, float(cnt), 0.0);
    }
    if (k == 27) return vec3(frac(x), lerp(x, y, 0.25), lerp(position, normal, vec3(ft)).z) +
        vec3(round(x * 1.3), roundEven(y * 0.7), 0.0);
    if (k == 28) {
        float diff = max(dot(normal, light_dir), 0.0);
        vec3 h3 = normalize(light_dir + view_dir);
        float spec = pow(max(dot(normal, h3), 0.0), 8.0);
        return vec3(diff, spec, time * 0.1) + position * 0.01;
    }
    if (k == 29) return vec3(pnoise(uv * 3.0 + vec2(x, 0.5)), gabor(uv * 2.0, 1.0 + ft, y),
                             gabor(vec2(x, y), 3.0, 0.25) * pnoise(position.xy));
    return vec3(-1.0, time, 0.0);
}
"""
SINK_CASES = 31  # cases 0..29 plus the fall-through return
SINK_PER_CASE = 2048


@functools.lru_cache(maxsize=1)
def _sink_inputs() -> dict[str, np.ndarray]:
    """The same base inputs repeated once per case, time = case + a fraction."""
    base = _inputs(SINK_PER_CASE, 7)
    rng = np.random.default_rng(8)
    tiled = {k: np.tile(v, (SINK_CASES, 1)) for k, v in base.items() if k != "time"}
    cases = np.repeat(np.arange(SINK_CASES), SINK_PER_CASE)
    tiled["time"] = (cases + rng.uniform(0, 0.999, cases.size)).astype(np.float32)
    return tiled


@functools.lru_cache(maxsize=1)
def _sink_expected() -> np.ndarray:
    return evaluate(_shader(KITCHEN_SINK).checked, _sink_inputs())


def test_kitchen_sink_calls_every_builtin_with_a_rule_and_every_alias():
    """Together, in one program: every builtin a band-limited rule or a canonical form
    concerns, and every alias (each builtin alone, in every target: tests/test_builtins.py)."""
    from clbl.ir.canonical import REWRITTEN
    from clbl.ir.elaborate import elaborate

    shader = _shader(KITCHEN_SINK)
    ruled = {n for n, b in BUILTINS.items() if b.candidate or b.becomes_candidate} | REWRITTEN
    called = {e.fn for e in walk(elaborate(shader.checked)) if isinstance(e, N.Call)}
    assert ruled <= called, ruled - called  # none folded away
    canonical = {e.fn for e in walk(shader.root) if isinstance(e, N.Call)}
    assert canonical & REWRITTEN == set() and ruled - REWRITTEN <= canonical, (
        ruled - REWRITTEN) ^ canonical
    assert set(shader.checked.inputs) == set(SCENE_NAMES)
    for alias in ("frac(", "lerp(", "roundEven("):
        assert alias in KITCHEN_SINK


def test_kitchen_sink_matches_interpreter():
    got = _program(KITCHEN_SINK).evaluate(_sink_inputs())
    expected = _sink_expected()
    assert got.shape == expected.shape == (SINK_CASES * SINK_PER_CASE, 3)
    assert np.isfinite(expected).all()
    failures = []
    for case in range(SINK_CASES):
        rows = slice(case * SINK_PER_CASE, (case + 1) * SINK_PER_CASE)
        ok = np.isclose(got[rows], expected[rows], rtol=RTOL, atol=ATOL)
        if not ok.all():
            r, c = np.argwhere(~ok)[0]
            failures.append(f"case {case}: {(~ok).sum()} values differ, e.g. row {r} channel {c}:"
                            f" opencl {got[rows][r, c]!r} vs interpreter {expected[rows][r, c]!r}")
    assert not failures, "\n".join(failures)


def _case_rows(case: int) -> slice:
    return slice(case * SINK_PER_CASE, (case + 1) * SINK_PER_CASE)


def test_kitchen_sink_int_semantics_are_c_semantics():
    """Cases 21 and 23 against plain Python integers: / and % truncate toward zero and int()
    truncates, on both sides (this checks the oracle itself too)."""
    inputs, expected = _sink_inputs(), _sink_expected()
    got = _program(KITCHEN_SINK).evaluate(inputs)
    x, y = inputs["uv"][:, 0], inputs["uv"][:, 1]
    i = np.floor(x * np.float32(3.0)).astype(np.int64)
    j = np.floor(y * np.float32(2.0)).astype(np.int64)
    j = np.where(j >= 0, j + 1, j)
    q = np.array([int(a / b) for a, b in zip(i.tolist(), j.tolist())])
    assert (q < 0).any() and (i - q * j < 0).any()  # negative quotients and remainders occur
    quotient_remainder = np.stack([q, i - q * j], axis=1)[_case_rows(21)]
    truncated = (np.trunc(x * np.float32(1.7)) + (np.floor(y) != 0))[_case_rows(23)]
    for result in (expected, got):
        np.testing.assert_array_equal(result[_case_rows(21), :2], quotient_remainder)
        np.testing.assert_array_equal(result[_case_rows(23), 0], truncated)


# --- random expressions (hypothesis) ---------------------------------------------------
#
# Two value classes keep the generated expressions well-conditioned, so that the 1-2 ulp by
# which two libms may differ never grows past the tolerance:
#  * exact: uv components, literals and int expressions under + - * (depth <= 2, |value| <=
#    ~4096) and, in the discontinuous test only, int(...) of uv and the floor-like builtins on
#    exact values. Both sides round these identically.
#  * bounded: libm results and combinations of them kept within |value| <= ~2 and with
#    Lipschitz constants <= ~2, so an ulp-level difference stays an ulp-level difference.
# A bounded value is never multiplied by a large exact one (that would turn its ulp error into
# a large absolute error that a later cancellation exposes).

_VARS = st.sampled_from(["uv.x", "uv.y", "uv.s", "uv.t", "radians(uv.x)", "degrees(uv.y)"])


def _lit(v: float) -> str:
    text = repr(float(np.float32(v)))
    return f"({text})" if text.startswith("-") else text


_FLOATS = st.one_of(st.sampled_from([0.0, 0.5, 1.0, 2.0, -1.0, 0.1, 3.0, 1e-3, -2.5]),
                    st.floats(-4, 4, allow_nan=False, width=32)).map(_lit)
_UNIT = st.floats(0, 1, width=32).map(_lit)
_PM1 = st.floats(-1, 1, width=32).map(_lit)
_INTS = st.integers(-5, 5).map(lambda i: f"({i})" if i < 0 else str(i))
_NONZERO = st.sampled_from(["2", "3", "(-2)", "(-3)", "5", "(-7)"])


def _fmt(template: str, *parts):
    return st.tuples(*parts).map(lambda args: template.format(*args))


def _int_expr():
    conv = _fmt("int(floor({} * {}))", _VARS, _FLOATS) | _fmt("int({} * {})", _VARS, _FLOATS)
    leaf = conv | _INTS
    return st.one_of(
        leaf,
        _fmt("({} {} {})", leaf, st.sampled_from(["+", "-", "*"]), leaf),
        _fmt("({} / {})", leaf, _NONZERO),
        _fmt("({} % {})", leaf, _NONZERO),
        _fmt("-({})", leaf),
    )


def _exact(depth: int, discontinuous: bool):
    if discontinuous:  # int(...) of uv jumps, so runtime int expressions are discontinuous too
        leaf = st.one_of(_VARS, _VARS, _FLOATS, _INTS, _fmt("float({})", _int_expr()),
                         _int_expr())
    else:  # int literals and constant int arithmetic only (folded, C semantics)
        leaf = st.one_of(_VARS, _VARS, _FLOATS, _INTS,
                         _fmt("({} {} {})", _INTS, st.sampled_from(["+", "-", "*"]), _INTS),
                         _fmt("float({} / {})", _INTS, _NONZERO),
                         _fmt("({} % {})", _INTS, _NONZERO))
    if depth == 0:
        return leaf
    sub = _exact(depth - 1, discontinuous)
    forms = [leaf, _fmt("({} {} {})", sub, st.sampled_from(["+", "-", "*"]), sub),
             _fmt("-({})", sub)]
    if discontinuous:
        forms += [
            _fmt("{}({})", st.sampled_from(["floor", "ceil", "trunc", "fract", "sign"]), sub),
            _fmt("mod({}, abs({}) + 0.5)", sub, sub),
            _fmt("step({}, {})", sub, sub),
            _fmt("({} > {} ? {} : {})", sub, sub, sub, sub),
            _fmt("({} <= {} && {} != {} ? {} : 1.5)", sub, sub, sub, sub, sub),
        ]
    return st.one_of(*forms)


def _bounded(depth: int, discontinuous: bool):
    e = _exact(2, discontinuous)
    base = st.one_of(
        _fmt("{}({})", st.sampled_from(["sin", "cos", "atan", "saturate"]), e),
        _fmt("exp(-abs({}))", e), _fmt("exp2(-abs({}))", e),
        e.map(lambda a: f"({a} / (abs({a}) + 1.0))"),
        _fmt("smoothstep(-2.0, 3.0, {})", e), _fmt("clamp({}, -1.5, 1.5)", e),
        _fmt("(log(abs({}) + 1.0) * 0.2)", e), _fmt("(log2(abs({}) + 1.0) * 0.15)", e),
        _fmt("(sqrt(abs({})) * 0.03)", e), _fmt("inversesqrt(abs({}) + 1.0)", e),
        _fmt("pow(abs({}) + 1.0, -{})", e, _UNIT), _fmt("tan(clamp({}, -1.0, 1.0))", e),
        _fmt("asin(clamp({}, -0.9, 0.9))", e), _fmt("(acos(clamp({}, -0.9, 0.9)) - 1.5)", e),
        _fmt("atan({}, abs({}) + 0.5)", e, e),
        _fmt("dot(vec2(sin({}), cos({})), vec2(0.6, -0.8))", e, e),
        _fmt("normalize(vec2({}, {}) + vec2(0.1, 0.0)).x", e, e),
        _fmt("cross(vec3(sin({0}), cos({1}), 0.5), vec3(0.3, sin({1}), cos({0}))).y", e, e),
        _fmt("mix(sin({}), cos({}), {})", e, e, _UNIT),
    )
    if depth == 0:
        return base
    f = _bounded(depth - 1, discontinuous)
    forms = [
        base,
        _fmt("(({} + {}) * 0.5)", f, f), _fmt("(({} - {}) * 0.5)", f, f),
        _fmt("({} * {} * 0.5)", f, f), _fmt("-({})", f), _fmt("mix({}, {}, {})", f, f, _UNIT),
        _fmt("{}({}, {})", st.sampled_from(["min", "max"]), f, f),
        _fmt("{}({})", st.sampled_from(["sin", "cos", "atan", "abs", "saturate"]), f),
        _fmt("clamp({}, -1.0, 1.0)", f), _fmt("exp(-abs({}))", f), _fmt("exp2(-abs({}))", f),
        _fmt("smoothstep(-2.0, 2.0, {})", f), _fmt("log(abs({}) + 1.0)", f),
        _fmt("(log2(abs({}) + 1.0) * 0.5)", f),
        _fmt("sqrt(abs({}) + 1.0)", f), _fmt("inversesqrt(abs({}) + 1.0)", f),
        f.map(lambda a: f"({a} / (abs({a}) + 1.0))"),
        _fmt("tan({} * 0.5)", f), _fmt("asin({} * 0.45)", f), _fmt("(acos({} * 0.45) - 1.5)", f),
        _fmt("pow(abs({}) * 0.5 + 0.5, {})", f, _PM1),
        _fmt("atan({}, abs({}) + 0.5)", f, f), _fmt("(length(vec2({}, {})) * 0.5)", f, f),
        _fmt("(distance(vec2({}, {}), vec2(0.5, -0.5)) * 0.5)", f, f),
    ]
    if discontinuous:
        forms += [
            _fmt("(floor({} * 2.0) * 0.5)", f), _fmt("fract({} * 3.0)", f),
            _fmt("(trunc({} * 2.0) * 0.5)", f),
            _fmt("{}({})", st.sampled_from(["sign", "ceil"]), f),
            _fmt("step({}, {})", f, f), _fmt("mod({}, 0.7)", f),
            _fmt("({} > {} ? {} : {})", f, f, f, f),
        ]
    return st.one_of(*forms)


def _top(discontinuous: bool):
    f, e = _bounded(2, discontinuous), _exact(2, discontinuous)
    return st.one_of(f, f, _fmt("({} + {})", f, e), _fmt("({} * {})", f, _FLOATS), e)


def _random_shader(exprs) -> str:
    joined = ",\n                ".join(exprs)
    return f"vec3 shade(vec2 uv)\n{{\n    return vec3({joined});\n}}\n"


RANDOM_UV = _uv_samples(4096, 11)
_RANDOM_SETTINGS = settings(max_examples=50, deadline=None, derandomize=True,
                            suppress_health_check=[HealthCheck.too_slow,
                                                   HealthCheck.data_too_large])


def _random_pair(exprs):
    source = _random_shader(exprs)
    shader = from_source(source, "random.glsl")
    expected = evaluate(shader.checked, {"uv": RANDOM_UV})
    got = ShaderProgram(shader.root).evaluate({"uv": RANDOM_UV})
    return source, got, expected


@_RANDOM_SETTINGS
@given(st.lists(_top(False), min_size=3, max_size=3))
def test_random_continuous_expressions_match_everywhere(exprs):
    source, got, expected = _random_pair(exprs)
    np.testing.assert_allclose(got, expected, rtol=RTOL, atol=ATOL, err_msg=source)


# floor/fract/step/sign/mod/?: jump where their argument crosses a threshold. Applied to an
# exact value both sides agree; applied to a libm result, an ulp of difference flips the pixels
# whose argument lies within that ulp of the threshold, a vanishing fraction (~1e-6 per
# discontinuity crossed). Allow at most 0.1% of the values (12 of 12288) to differ, all others
# must match as tightly as the continuous case.
MAX_FLIPPED = 1e-3


@_RANDOM_SETTINGS
@given(st.lists(_top(True), min_size=3, max_size=3))
def test_random_discontinuous_expressions_match(exprs):
    source, got, expected = _random_pair(exprs)
    bad = ~np.isclose(got, expected, rtol=RTOL, atol=ATOL, equal_nan=True)
    assert bad.mean() <= MAX_FLIPPED, (f"{bad.sum()} of {bad.size} values differ, e.g. uv ="
                                       f" {RANDOM_UV[np.argwhere(bad)[0][0]]}\n{source}")


def test_literal_printing_round_trips():
    for v in [0.1, 1e-7, 3e-12, 1e7, 123456789.0, -2.5, 0.0, -0.0, 1.0 / 3.0, 65504.0,
              float(np.finfo(np.float32).max), float(np.finfo(np.float32).tiny)]:
        text = opencl.float_literal(v)
        assert text.endswith("f")
        assert np.float32(float(text[:-1].strip("()"))) == np.float32(v), (v, text)


# --- lane counts -----------------------------------------------------------------------

LANE_COUNTS = (1, 4, 8, 16)
LANE_VIEWS = view_set("paper", 24, 16)


def test_lane_counts_agree_on_evaluate():
    inputs = _sink_inputs()
    results = {lanes: _program(KITCHEN_SINK, lanes).evaluate(inputs) for lanes in LANE_COUNTS}
    for lanes in LANE_COUNTS[:-1]:
        np.testing.assert_allclose(results[lanes], results[16], rtol=1e-6, atol=1e-6,
                                   err_msg=f"lanes={lanes} vs lanes=16")


@pytest.mark.parametrize("path", [ROOT / "shaders" / "circles1.glsl"], ids=["circles1"])
def test_lane_counts_agree_on_renders(path):
    """1 spp puts pixels on lanes, n spp samples: both must not depend on the lane count
    (n spp sums in a different order per lane count, hence the 1e-6)."""
    source = _file_source(path)
    one = {lanes: _program(source, lanes).render_1spp(LANE_VIEWS) for lanes in LANE_COUNTS}
    ss = {lanes: _program(source, lanes).render_ss(LANE_VIEWS, 20, 5) for lanes in LANE_COUNTS}
    for lanes in LANE_COUNTS[:-1]:
        np.testing.assert_array_equal(one[lanes], one[16], err_msg=f"1 spp, lanes={lanes}")
        np.testing.assert_allclose(ss[lanes], ss[16], rtol=1e-6, atol=1e-6,
                                   err_msg=f"20 spp, lanes={lanes}")


# --- renders against the numpy scene --------------------------------------------------

SMOOTH_SCENE = """
vec3 shade(vec2 uv, vec3 position, vec3 normal, vec3 light_dir, vec3 view_dir, float time)
{
    float diffuse = max(dot(normal, light_dir), 0.0);
    float rim = 1.0 - abs(dot(normal, view_dir));
    return vec3(uv.x * 0.1 + uv.y * 0.05, diffuse * 0.5 + rim * 0.25 + time * 0.1,
                position.x * 0.2 - position.y * 0.1 + view_dir.z * 0.3);
}
"""
SMOOTH_UV = "float shade(vec2 uv) { return uv.x * 0.1; }"
RENDER_VIEWS = view_set("paper", 64, 48) + (
    View(Camera(height=0.7, pitch_deg=12.0, rotation_deg=33.0, offset=(0.4, -1.3), time=1.75),
         64, 48, "timed"),
)


def _interp_at_pixel_centres(source: str, view: View) -> tuple[np.ndarray, np.ndarray]:
    shader = _shader(source)
    x, y = pixel_centers(view.width, view.height)
    scene = scene_inputs(view.camera, view.width, view.height, x, y)
    value = evaluate(shader.checked, _entry_inputs(shader, scene))
    value = value.reshape(view.height, view.width, -1)
    return value, scene["hit"].reshape(view.height, view.width)


# The device computes the scene itself in float32 (ray, plane hit, texture transform, rsqrt),
# the numpy reference in float64 rounded once: uv differs by a few float32 ulps, more close to
# the horizon where t = -h/D.z grows fast (D.z itself is formed without cancellation). 1e-4
# relative covers that; the absolute 1e-5 covers components that cross zero.
RENDER_RTOL, RENDER_ATOL = 1e-4, 1e-5


def test_1spp_render_matches_interpreter_on_scene_inputs():
    image = _program(SMOOTH_SCENE).render_1spp(RENDER_VIEWS)
    assert image.shape == (len(RENDER_VIEWS), 48, 64, 3)
    for v, view in enumerate(RENDER_VIEWS):
        expected, hit = _interp_at_pixel_centres(SMOOTH_SCENE, view)
        assert hit.any() and not hit.all(), view.name  # the horizon is in view
        np.testing.assert_allclose(image[v][hit], expected[hit], rtol=RENDER_RTOL,
                                   atol=RENDER_ATOL, err_msg=view.name)
        assert (image[v][~hit] == 0).all(), view.name  # misses are background


UV_PROBE = "vec3 shade(vec2 uv) { return vec3(uv, 0.0); }"


def test_1spp_render_of_example_shaders_matches_interpreter_on_device_uv():
    """The example shaders are discontinuous or, like fract, keep the absolute uv error while
    dropping its magnitude, so they are compared on the uv the device itself computed (read
    back through a probe shader; the test above holds that uv to the numpy scene)."""
    device_uv = _program(UV_PROBE).render_1spp(RENDER_VIEWS)[..., :2]
    for path in SHADER_FILES:
        source = _file_source(path)
        image = _program(source).render_1spp(RENDER_VIEWS)
        for v, view in enumerate(RENDER_VIEWS):
            _, hit = _interp_at_pixel_centres(UV_PROBE, view)
            expected = evaluate(_shader(source).checked, {"uv": device_uv[v][hit]})
            got = image[v][hit]  # (n, C): grey shaders have one channel, RGB ones three
            np.testing.assert_allclose(got.reshape(len(got), -1),
                                       np.asarray(expected).reshape(len(got), -1), rtol=RTOL,
                                       atol=ATOL, err_msg=f"{path.stem} {view.name}")
            assert (image[v][~hit] == 0).all()


# A camera whose field of view lies below the horizon: there a Gaussian sample can land just
# beside the horizon, where uv is huge and its float32 relative error large, which would make
# one sample dominate a pixel's mean.
SS_VIEW = View(Camera(height=1.3, pitch_deg=40.0, rotation_deg=17.0, offset=(0.3, -0.2)), 32, 32)


@pytest.mark.parametrize("mode", list(MODES))
def test_nspp_render_matches_numpy_average_over_the_exact_samples(mode):
    spp, seed, sigma = 16, 1234, 0.5
    assert not SS_VIEW.camera.horizon_visible
    image = _program(SMOOTH_UV).render_ss([SS_VIEW], spp, seed, mode=mode)[0, :, :, 0]
    w, h = SS_VIEW.width, SS_VIEW.height
    pixels = np.arange(w * h)
    offsets = pixel_sample_offsets(sample_pattern(spp, seed), seed, pixels, sigma, mode)
    if mode == "fixed":  # every pixel the same offsets
        assert (offsets == offsets[:1]).all()
    else:  # decorrelated between neighbours
        assert not np.allclose(offsets[0], offsets[1])
    cx, cy = pixel_centers(w, h)
    x = (cx[:, None] + offsets[..., 0]).ravel()
    y = (cy[:, None] + offsets[..., 1]).ravel()
    scene = scene_inputs(SS_VIEW.camera, w, h, x, y)
    assert scene["hit"].all()
    value = evaluate(_shader(SMOOTH_UV).checked, {"uv": scene["uv"]})
    expected = value.reshape(w * h, spp).mean(axis=1).reshape(h, w)
    np.testing.assert_allclose(image, expected, rtol=RENDER_RTOL, atol=RENDER_ATOL)
    # the samples really are spread: the mean differs from the value at the centre
    centre, _ = _interp_at_pixel_centres(SMOOTH_UV, SS_VIEW)
    assert np.abs(image - centre[..., 0]).max() > 1e-4


def test_checker_supersampling_converges():
    source = _file_source(ROOT / "shaders" / "checker.glsl")
    program = _program(source)
    views = view_set("paper", 64, 64)
    truth = program.render_ss(views, 2048, SEEDS["ground_truth"])
    one = rmse(program.render_1spp(views), truth)
    sixteen = rmse(program.render_ss(views, 16, SEEDS["baseline"]), truth)
    assert one > 0.05, one  # aliasing is visible at 1 spp
    assert sixteen < 0.5 * one, (sixteen, one)


# --- tables, DAGs, errors, golden -----------------------------------------------------

def test_every_builtin_is_declared_once_and_every_table_keyed_by_it_agrees():
    """A builtin's spellings and derivative are part of its declaration (clbl.builtins):
    every target spells every builtin, None exactly for the geometric ones (the lowering
    expands them), atan by arity; each derivative formula compiles for each arity; the
    band-limiting rules, the moments' second moments and clamped-domain functions name only
    declared builtins (``sq`` is the rule table's own square, a candidate that is no
    builtin)."""
    from clbl.bandlimit.derivatives import DERIVATIVES
    from clbl.bandlimit.moments import POINT_VALUES, SECOND
    from clbl.bandlimit.rules import RULES
    from clbl.builtins import TARGETS
    from clbl.ir import build as B

    assert set(DERIVATIVES) == set(BUILTINS)
    for target in TARGETS:
        assert {n for n, b in BUILTINS.items() if b.spelling(target) is None} == {
            b.name for b in BUILTINS.values() if b.geometric}
    assert [BUILTINS["atan"].spelling(t, 2) for t in TARGETS] == ["atan2", "atan", "atan2",
                                                                  "atan2"]
    assert BUILTINS["fract"].spelling("hlsl") == "frac" and BUILTINS["mix"].spelling(
        "wgsl") == "mix"
    x = N.Input("x", "float")
    for name, b in BUILTINS.items():
        if b.geometric or b.vector_args:
            continue
        for arity in b.arities:  # d/dx of f(x, x, ...) is an IR expression of x
            d = DERIVATIVES[name]((x,) * arity, (B.ONE,) * arity)
            assert isinstance(d, N.Expr), name
    assert set(POINT_VALUES) <= set(BUILTINS)
    assert set(RULES) - {"sq"} <= set(BUILTINS) and set(SECOND) <= set(RULES)


def _deep_source(depth: int) -> str:
    body = "".join("    x = a * x + b * x;\n" for _ in range(depth))
    return ("float shade(vec2 uv)\n{\n    float x = uv.x;\n"
            "    float a = 0.5 + 0.01 * sin(uv.y);\n    float b = 0.5 - 0.01 * cos(uv.y);\n"
            f"{body}    return x;\n}}\n")


def test_deep_shared_dag_stays_linear():
    """64 levels of ``x = a*x + b*x`` use x twice per level: as a tree it would have 2^64
    nodes. Depths grow step by step so that an exponential pass fails at a small depth
    instead of hanging at 64. The work is counted in Python calls (front end and
    elaboration, then printing), which must grow no faster than 1.5 times the depth."""
    from clbl.testing.tools import python_calls

    sizes, work, previous = {}, {}, None
    from_source(_deep_source(4))  # (the grammar and the caches, once)
    for depth in (8, 16, 24, 32, 64):
        front, shader = python_calls(lambda: from_source(_deep_source(depth)))
        printing, text = python_calls(lambda: shade_function(shader.root))
        nodes = len(walk(shader.root))
        sizes[depth], work[depth] = len(text), (front, printing)
        if previous is not None:
            assert nodes <= 3 * depth + 16, (depth, nodes)
            assert sizes[depth] / sizes[previous] < 1.2 * depth / previous, sizes
            for phase, now, before in zip(("front end", "printing"), work[depth], work[previous]):
                assert now / before < 1.5 * depth / previous, (phase, work)
        previous = depth
    assert 1.8 < sizes[64] / sizes[32] < 2.2, sizes

    source = _deep_source(64)
    uv = _uv_samples(4096, 3)
    expected = evaluate(_shader(source).checked, {"uv": uv})
    assert np.isfinite(expected).all()
    got = _program(source).evaluate({"uv": uv})
    np.testing.assert_allclose(got, expected, rtol=RTOL, atol=ATOL)


def test_build_failure_shows_the_generated_line(monkeypatch):
    import dataclasses

    monkeypatch.setitem(BUILTINS, "sin", dataclasses.replace(
        BUILTINS["sin"], spellings=(("opencl", "clbl_no_such_builtin"),)))
    shader = from_source("float shade(vec2 uv) { return sin(uv.x * 1.25) + 0.5; }")
    with pytest.raises(KernelBuildError) as info:
        ShaderProgram(shader.root)
    text = str(info.value)
    assert "generated source line" in text
    assert "clbl_no_such_builtin" in text
    # the reported line number points at the offending line of the generated program
    line = int(re.search(r"generated source line (\d+):", text).group(1))
    assert "clbl_no_such_builtin" in program_source(shader.root).splitlines()[line - 1]


def test_golden_checker_opencl():
    text = shade_function(load(ROOT / "shaders" / "checker.glsl").root)
    if os.environ.get("CLBL_UPDATE_GOLDEN") == "1":
        GOLDEN.parent.mkdir(parents=True, exist_ok=True)
        GOLDEN.write_text(text)
    assert GOLDEN.exists(), f"{GOLDEN} is missing; create it with CLBL_UPDATE_GOLDEN=1"
    assert text == GOLDEN.read_text(), (
        f"generated code for checker.glsl changed; if intended, regenerate {GOLDEN.name} with"
        " CLBL_UPDATE_GOLDEN=1 and review the diff")


def test_a_conversion_of_a_constant_to_bool_is_a_lane_condition():
    """bool(0.98) as a select's condition was CLBL_NONZERO(0.98f), a scalar int beside lane
    values: PoCL refused select() as ambiguous (found by the pipeline fuzz, in a band-limited
    shader whose gradient widths left the conversion unfolded)."""
    uv_s = N.Swizzle(N.Input("uv", "vec2"), (0,), "float")
    cond = N.Construct("bool", (N.Const(0.98, "float"),))
    root = N.Select(cond, uv_s, N.Const(2.0, "float"), "float")
    program = ShaderProgram(root)
    uv = np.array([[0.25, 0.5], [0.75, 0.5]], np.float32)
    np.testing.assert_allclose(program.evaluate({"uv": uv}), [0.25, 0.75])
    # and int(2.5) of a literal: convert_int16(2.5f) was ambiguous the same way
    as_int = N.Construct("float", (N.Construct("int", (N.Const(2.5, "float"),)),))
    root = N.Op("add", (uv_s, as_int), "float")
    np.testing.assert_allclose(ShaderProgram(root).evaluate({"uv": uv}), [2.25, 2.75])


def test_build_errors_show_the_generated_line_for_every_log_format():
    from clbl.render import _build_error

    source = "a\nb\nconst lanef t = select(in[14], t1, CLBL_NONZERO(0.98f));\n"
    for log in ("error: /root/.cache/pocl/kcache/tempfile_x.cl:3:24 <Spelling=/usr/share/pocl/"
                "include/_builtin_renames.h:177:24>: call to '_cl_select' is ambiguous",
                "/tmp/x.cl:3:24: error: call to '_cl_select' is ambiguous"):
        text = str(_build_error(source, log))
        assert "generated source line 3:24: call to '_cl_select' is ambiguous" in text, text
        assert "select(in[14]" in text and "\n" + " " * 23 + "^" in text


def test_the_smallest_int_is_a_literal_of_int_type():
    """-2147483648 printed as such is -(2147483648), a long in OpenCL C beside int lanes
    (found by the pipeline fuzz) and out of range in GLSL."""
    from clbl.codegen.ctree import int_text

    assert int_text(-2**31) == "(-2147483647 - 1)" and int_text(-5) == "-5"
    uv_s = N.Swizzle(N.Input("uv", "vec2"), (0,), "float")
    k = N.Construct("int", (N.Op("mul", (uv_s, N.Const(8.0, "float")), "float"),))
    total = N.Op("add", (N.Const(-2**31, "int"), k), "int")
    root = N.Construct("float", (N.Op("ne", (total, N.Const(0, "int")), "bool"),))
    uv = np.array([[0.1, 0.5], [0.9, 0.5]], np.float32)
    np.testing.assert_allclose(ShaderProgram(root).evaluate({"uv": uv}), [1.0, 1.0])


def test_every_declared_derivative_agrees_with_finite_differences():
    """Each builtin's ``d`` formula (clbl.builtins), compiled by the gradient model, against
    central differences of the builtin's own numpy reference, at points where each is smooth
    (arguments in (0.3, 1.4); smoothstep's edges and clamp's bounds in order)."""
    from clbl.bandlimit.derivatives import Derivative
    from clbl.ir import build as B
    from clbl.ir.evaluate import evaluate_ir

    uv = N.Input("uv", "vec2")
    s, t = B.component(uv, 0), B.component(uv, 1)
    scalars = [B.add(B.f(0.3), B.mul(B.f(0.2), s)), B.add(B.f(0.6), B.mul(B.f(0.3), t)),
               B.add(B.f(0.35), B.mul(B.f(0.6), B.mul(s, t)))]
    rng = np.random.default_rng(4)
    points = rng.uniform(0.05, 0.95, (2048, 2)).astype(np.float32)
    h = np.float32(1e-3)
    for name, b in BUILTINS.items():
        for params, _ in b.signatures:
            if b.vector_args:
                args = [N.Construct("vec2", tuple(scalars[:2]))] + scalars[:len(params) - 1]
            elif b.geometric:
                size = 3 if params[0] == "V" else 2
                args = [N.Construct(f"vec{size}", tuple(scalars[i:i + size]) if size == 2
                                    else tuple(scalars))
                        for i in range(len(params))]
            else:
                args = scalars[:len(params)]
                with np.errstate(all="ignore"):
                    inside = np.isfinite(b.numpy(*(evaluate_ir(a, {"uv": points})
                                                   for a in args))).all()
                if not inside:  # (a domain above 1: acosh)
                    args = [B.add(a, B.ONE) for a in args]
                if name == "smoothstep":  # (e0 < e1: GLSL leaves the rest undefined)
                    args = [scalars[0], B.add(scalars[0], B.f(0.4)), scalars[2]]
                if name == "clamp":  # (lo < hi, likewise; x below, inside and above)
                    args = [scalars[2], scalars[0], B.add(scalars[0], B.f(0.4))]
            e = B.call(name, *args)
            if T.size(e.ty) > 1:
                e = B.component(e, 0)
            ds, dt = Derivative()(e)
            for d, step in ((ds, [h, 0]), (dt, [0, h])):
                step = np.asarray(step, np.float32)
                plus = evaluate_ir(e, {"uv": points + step}).astype(np.float64)
                minus = evaluate_ir(e, {"uv": points - step}).astype(np.float64)
                numeric = (plus - minus) / (2 * h)
                got = np.broadcast_to(evaluate_ir(d, {"uv": points}), numeric.shape) \
                    if not B.is_zero(d) else np.zeros_like(numeric)
                if name in ("floor", "ceil", "trunc", "sign", "step"):
                    numeric = np.where(np.abs(numeric) > 1, 0.0, numeric)  # its jumps
                err = np.median(np.abs(got - numeric) / (1 + np.abs(numeric)))
                assert err < (0.05 if b.vector_args else 2e-3), (name, params, err)


def test_a_kernel_build_prints_nothing(capfd, recwarn):
    """clang's "1 warning generated." (here: ``a > b | c > d``, which -Wparentheses questions)
    and pyopencl's CompilerWarning are no user's business; a failed build reports its log."""
    import uuid

    salt = int(uuid.uuid4()) % 10**6 * 1e-9  # a source PoCL has not cached
    shader = from_source("float f(vec2 uv) { float t = 0.0; for (int i = 0; i < 80; i++) {"
                         " if (t > uv.y) return t; t += 0.01; if (t > uv.x + %r) break; }"
                         " return -1.0; } float shade(vec2 uv) { return f(uv); }" % salt)
    # (a loop that stays one: its stop condition, t + 0.01 - x > 0 | (returned | broke))
    ShaderProgram(shader.root).evaluate({"uv": np.full((64, 2), 0.7, np.float32)})
    assert "warning" not in capfd.readouterr().err
    assert not [w for w in recwarn if type(w.message).__name__ == "CompilerWarning"]


def test_a_long_chain_of_selects_prints_shallow_and_builds():
    """A 2,500-arm ?: ladder band-limited: the readable GLSL printer recursed through the
    blends' operator chain (a RecursionError), and PoCL's LLVM overflowed the main thread's
    stack building the chain of dependent selects (a segfault)."""
    from clbl.bandlimit.transform import bandlimit
    from clbl.codegen.ctree import MAX_INLINE_DEPTH
    from clbl.codegen.pretty import pretty

    n = 2500
    shader = from_source("float shade(vec2 uv) {\n    return " + "".join(
        f"uv.x > {i / n:.5f} ? {i}.0 : " for i in range(n)) + "0.0;\n}\n")
    bl = bandlimit(shader.root, "all", "tent").root
    text = pretty(bl)
    statements = [line for line in text.splitlines() if line.strip().endswith(";")]
    assert len(statements) > n
    assert max(line.count("(") for line in statements) <= 2 * MAX_INLINE_DEPTH + 8
    uv = np.linspace(-0.1, 1.1, 4096, dtype=np.float32)
    points = {"uv": np.stack([uv, uv], 1)}
    got = np.asarray(ShaderProgram(shader.root).evaluate(points))
    want = np.select([uv > np.float32(i / n) for i in range(n)],
                     [float(i) for i in range(n)], 0.0)
    np.testing.assert_array_equal(got.ravel(), want)


@pytest.mark.parametrize("target", ["opencl", "glsl", "wgsl"])
def test_a_lazy_select_runs_each_side_in_a_branch_and_what_both_read_once_outside(target):
    """c ? f(x) : g(x) with a dear x both sides read: x once, before the branches; each side's
    own work inside its branch; on the device, the value of a select."""
    from clbl.codegen.glsl import GLSLTarget
    from clbl.codegen.lower import lower
    from clbl.codegen.wgsl import WGSLTarget
    from clbl.ir import build as B

    uv = N.Input("uv", "vec2")
    s, t = N.Swizzle(uv, (0,), "float"), N.Swizzle(uv, (1,), "float")
    x = B.call("sin", B.mul(s, B.f(7.0)))  # read by both sides
    near = B.call("exp", B.mul(x, t))
    far = B.call("cos", B.add(x, t))
    root = B.lazy(B.cmp("lt", t, B.f(0.0)), near, far)
    kind = {"opencl": opencl.OpenCLTarget, "glsl": GLSLTarget, "wgsl": WGSLTarget}[target]()
    text = "\n".join(str(d) for d in lower(root, kind).decls)
    assert text.count("CGuard(") == 2
    outside = re.sub(r"CGuard\(.*", "", text.split("CGuard(")[0])
    assert "'sin'" in outside and "'exp'" not in outside and "'cos'" not in outside
    assert text.count("'sin'") == 1
    if target == "opencl":
        points = {"uv": np.stack([np.linspace(-1, 1, 64), np.linspace(-1, 1, 64)], 1
                                 ).astype(np.float32)}
        got = np.asarray(ShaderProgram(root).evaluate(points))
        u = points["uv"].astype(np.float64)
        xs = np.sin(7.0 * u[:, 0])
        want = np.where(u[:, 1] < 0, np.exp(xs * u[:, 1]), np.cos(xs + u[:, 1]))
        np.testing.assert_allclose(got, want, atol=2e-6)


def test_the_readable_print_writes_bit_casts_and_complements():
    """floatBitsToUint and ~ (an integer hash's, lygia's and PCG's): the readable GLSL of
    bandlimited.glsl took every operator but neg and not for a binary one (a KeyError after a
    finished search)."""
    from clbl.codegen.pretty import pretty

    shader = from_source(
        "float h(vec2 p) { uvec2 q = floatBitsToUint(p * 3.1); q = ~q ^ (q >> 3u);\n"
        "    return float((q.x + q.y) & 255u) / 255.0; }\n"
        "vec3 shade(vec2 uv) { return vec3(h(floor(uv * 4.0)), step(0.5, fract(uv.x)),\n"
        "    uintBitsToFloat(floatBitsToUint(uv.y) ^ 1u)); }\n")
    text = pretty(shader.root)
    assert "floatBitsToUint(" in text and "uintBitsToFloat(" in text and "~" in text
