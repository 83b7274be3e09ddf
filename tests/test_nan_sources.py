"""NaN sources, fuzzed: seeded random shaders, each with one operation that makes NaN or an
infinity on part of the plane (the square root, logarithm or power of a value that goes
negative, a division or ``mod`` by one that crosses zero, ``acos`` past 1, ``normalize`` of a
vector that vanishes, an ``exp`` that overflows) planted on a known line among ordinary ones.
For every one:

- ``clbl check``'s finder names the planted line as where the first non-finite value comes from;
- the band-limited shader (every node replaced, every width model) is non-finite only where
  the shader itself is, in numpy and on the device, at random points and footprints;
- the device and numpy agree on where the shader itself is not finite.
"""

from __future__ import annotations

import random

import numpy as np
import pytest

from clbl.bandlimit.transform import bandlimit
from clbl.ir.evaluate import evaluate_ir
from clbl.metrics.nonfinite import scene_nonfinite
from clbl.render import ShaderProgram
from clbl.shader import from_source

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

PLANTED_LINE = 5
MODELS = ("dataflow", "gradient", "moments")

# finite for every finite argument ({} is the argument, k a constant)
_SAFE = ("sin({} * {k})", "fract({} * {k})", "abs({})", "floor({} * {k})", "{} * {k} + {k}",
         "smoothstep(-{k}, {k}, {})", "step({k}, {})", "cos({}) * {k}", "clamp({}, -{k}, {k})")
_INPUTS = ("uv.x", "uv.y", "length(uv)", "uv.x * uv.y", "uv.x - uv.y")
# not finite on part of the plane: a goes negative there, z is 0 on a band of it
_SOURCES = ("sqrt({a})", "log({a})", "log2({a} * {b})", "inversesqrt({a})", "pow({a}, {b})",
            "acos({a} * 4.0)", "{b} / {z}", "mod({b}, {z})", "1.0 / ({z} * {b})",
            "normalize(vec2({z}, 0.0)).x", "exp({a} * 400.0)", "sqrt({a}) * {b}",
            "log({a}) + pow({b}, 0.5)", "asin({a} - 1.0)")
_COMBINE = ("{c} * 0.25 + {d}", "fract({c}) + {d} * 0.5", "mix({d}, {c}, 0.3)",
            "{d} + abs({c}) * 0.1", "sin({c}) * {d}")


def _safe(rng: random.Random, inner: str) -> str:
    k = f"{rng.uniform(0.5, 3.0):.2f}"
    return rng.choice(_SAFE).format(inner, k=k)


def nan_shader(seed: int) -> tuple[str, str]:
    """(source, the planted operation) of program ``seed``; the planted one is on line 5."""
    rng = random.Random(seed)
    a = _safe(rng, rng.choice(_INPUTS))
    b = _safe(rng, rng.choice(_INPUTS))
    shift = f"{rng.uniform(0.1, 0.9):.2f}"  # (every safe form takes values on both sides)
    source = rng.choice(_SOURCES)
    planted = source.format(a=f"(a - {shift})", b="b", z=f"floor(a - {shift})")
    d = _safe(rng, "a")
    ret = rng.choice(_COMBINE).format(c="c", d="d")
    lines = ["float shade(vec2 uv)", "{", f"    float a = {a};", f"    float b = {b};",
             f"    float c = {planted};", f"    float d = {d};", f"    return {ret};", "}", ""]
    assert lines[PLANTED_LINE - 1].startswith("    float c = ")
    return "\n".join(lines), source


SEEDS = range(40)


def _points(n: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    return {"uv": rng.uniform(-4, 4, (n, 2)).astype(np.float32),
            "sigma": (10.0 ** rng.uniform(-4, 0.5, (n, 2))).astype(np.float32),
            "sigma_st": np.zeros(n, np.float32)}


def _bad(values) -> np.ndarray:
    values = np.asarray(values, np.float64)
    return ~np.isfinite(values.reshape(len(values), -1)).all(axis=1)


def test_the_generator_plants_non_finite_values_in_most_programs():
    made = 0
    for seed in SEEDS:
        shader = from_source(nan_shader(seed)[0], f"nan{seed}.glsl")
        made += bool(_bad(evaluate_ir(shader.root, _points(4096, seed))).any())
    assert made >= 0.75 * len(SEEDS)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_first_non_finite_value_is_found_on_the_planted_line(seed):
    source, planted = nan_shader(seed)
    found = scene_nonfinite(from_source(source, f"nan{seed}.glsl"))
    if found is None:  # (the planted operation stays finite on the paper views)
        return
    share, first = found
    assert 0 < share <= 1 and first is not None, planted
    node, _ = first
    assert node.span is not None and node.span.line == PLANTED_LINE, (planted, node)


@pytest.mark.parametrize("seed", SEEDS)
def test_band_limiting_makes_no_non_finite_value_the_shader_does_not(seed):
    source, planted = nan_shader(seed)
    shader = from_source(source, f"nan{seed}.glsl")
    points = _points(2048, seed)
    device = np.asarray(ShaderProgram(shader.root).evaluate(points))
    host = evaluate_ir(shader.root, points)
    assert (_bad(device) == _bad(host)).mean() >= 0.995, planted  # (a rounding at a boundary)
    shader_bad = _bad(device) | _bad(host)
    for model in MODELS:
        bl = bandlimit(shader.root, "all", "tent", model).root
        for where, values in (("numpy", evaluate_ir(bl, points)),
                              ("device", ShaderProgram(bl).evaluate(points))):
            made = _bad(values) & ~shader_bad
            assert not made.any(), (f"{model}, {where}: {made.sum()} points, e.g. "
                                    f"{points['uv'][made][0]} σ {points['sigma'][made][0]}; "
                                    f"{planted}\n{source}")


def test_the_programs_reach_rules_that_would_make_values_non_finite():
    """What the test above holds to is not vacuous: unguarded, the rules' own values (a
    footprint reaching below 0 under a square root or a logarithm) are not finite where the
    shader is, for a share of these programs; the band-limited shader computes the shader
    as written there (N.Guard)."""
    from clbl.ir import nodes as N

    reached = 0
    for seed in SEEDS[::2]:
        shader = from_source(nan_shader(seed)[0], f"nan{seed}.glsl")
        points = _points(2048, seed)
        shader_bad = _bad(evaluate_ir(shader.root, points))
        bl = bandlimit(shader.root, "all", "tent", "dataflow").root
        if isinstance(bl, N.Guard):
            reached += bool((_bad(evaluate_ir(bl.value, points)) & ~shader_bad).any())
    assert reached >= 3
