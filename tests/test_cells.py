"""Cell functions (clbl/bandlimit/cells.py): subprograms that read the pixel only through
quantizers (floor, round, int(), ...) are one candidate, blurred by what the footprint covers
of each neighbouring cell.

- recognition: a float hash and an integer hash of a lattice cell, Blender's integer checker,
  a rounding and a truncation; not value noise (it reads fract too), not a function of uv;
- the blur against an independent float64 reference (every cell the kernel reaches, its mass
  from the kernel's CDF, the shader evaluated at the cell's centre) for every kernel at widths
  the window spans, and the limits: w -> 0 is the shader itself, w -> oo the window's mean;
- the band-limited shader renders far closer to the truth than the shader at one sample, and
  exports to every target.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from clbl.bandlimit.cells import MAX_EVALUATIONS, radius_for
from clbl.bandlimit.primitives import KERNELS, SQRT3, SQRT6
from clbl.bandlimit.transform import bandlimit, candidates
from clbl.export.forms import TARGETS, export_all
from clbl.export.validate import check_all
from clbl.ir.evaluate import evaluate_ir
from clbl.shader import from_source

HASH = "float h(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453); }\n"

#: name -> (source, axes as (a, b, offset, on s or t): X = a * coordinate + b, cells bounded at
#: the integers + offset)
CASES = {
    "float hash of a cell": (HASH + """
float shade(vec2 uv)
{
    return h(floor(vec2(4.0 * uv.s + 0.3, 3.0 * uv.t - 0.2)));
}""", [(4.0, 0.3, 0.0, 0), (3.0, -0.2, 0.0, 1)]),
    "integer hash of a cell": ("""
uint mix_bits(uint x) { x ^= x >> 15u; x *= 0x2c1b3c6du; x ^= x >> 12u; return x; }
float shade(vec2 uv)
{
    ivec2 c = ivec2(floor(vec2(5.0, 2.5) * uv));
    uint k = mix_bits(uint(c.x + 64) * 73856093u ^ uint(c.y + 64) * 19349663u);
    return float(k & 1023u) / 1023.0;
}""", [(5.0, 0.0, 0.0, 0), (2.5, 0.0, 0.0, 1)]),
    "Blender's integer checker": ("""
float shade(vec2 uv)
{
    int xi = int(abs(floor(3.0 * uv.s)));
    int yi = int(abs(floor(3.0 * uv.t)));
    return (xi % 2 == yi % 2) ? 0.9 : 0.1;
}""", [(3.0, 0.0, 0.0, 0), (3.0, 0.0, 0.0, 1)]),
    "rounded bands": ("""
float shade(vec2 uv)
{
    float k = round(6.0 * uv.s);
    return fract(k * 0.618034) * k / (1.0 + abs(k));
}""", [(6.0, 0.0, 0.5, 0)]),
    "truncation through zero": ("""
float shade(vec2 uv)
{
    int i = int(4.0 * uv.t - 2.0);
    return float((i * i + 3 * i) % 5) * 0.25;
}""", [(4.0, -2.0, 0.0, 1)]),
}


#: the cases that repeat every few cells: the periodic form of their cells, not a window
#: (clbl.bandlimit.cells.periodic_form)
PERIODIC = {"Blender's integer checker"}


def _cdf(kernel: str, z: np.ndarray) -> np.ndarray:
    """The kernel's CDF at z standard deviations (variance-matched box and tent)."""
    if kernel == "gauss":
        return 0.5 * (1.0 + np.vectorize(math.erf)(z / math.sqrt(2.0)))
    if kernel == "box":
        return np.clip((z / SQRT3 + 1.0) / 2.0, 0.0, 1.0)
    u = np.clip(z / SQRT6, -1.0, 1.0)  # tent of half-width sqrt(6) sigma
    return np.where(u < 0.0, 0.5 * (1.0 + u) ** 2, 1.0 - 0.5 * (1.0 - u) ** 2)


def _reference(shader, axes, uv: np.ndarray, sigma: float, kernel: str) -> np.ndarray:
    """The exact blur of a cell function: every cell within 12 of the point's, weighted by the
    kernel's mass over it, valued by the shader at the cell's centre."""
    per_axis = []
    for a, b, offset, coord in axes:
        x = a * uv[:, coord] + b - offset
        base = np.floor(x)
        w = abs(a) * sigma
        cells = []
        for o in range(-12, 13):
            lo, hi = base + o - x, base + o + 1 - x
            mass = _cdf(kernel, hi / w) - _cdf(kernel, lo / w)
            centre = (base + o + 0.5 + offset - b) / a
            cells.append((mass, coord, centre))
        per_axis.append(cells)
    total = np.zeros(len(uv))
    for choice in itertools.product(*per_axis):
        point, weight = uv.astype(np.float64).copy(), np.ones(len(uv))
        for mass, coord, centre in choice:
            point[:, coord] = centre
            weight = weight * mass
        keep = weight > 1e-12
        if keep.any():
            values = evaluate_ir(shader.root, {"uv": point[keep].astype(np.float32)})
            total[keep] += weight[keep] * values.astype(np.float64)
    return total


def _points(n=48, seed=3):
    return np.random.default_rng(seed).uniform(-0.6, 1.4, (n, 2)).astype(np.float32)


@pytest.mark.parametrize("name", CASES)
def test_recognized_as_one_cell_function(name):
    source, axes = CASES[name]
    shader = from_source(source, f"{name}.glsl")
    kind = "piecewise" if name in PERIODIC else "cells"
    assert list(candidates(shader.root).values()) == [kind], shader.candidates
    (site,) = [s for s in shader.candidates if s.builtin == kind]
    assert site.span.line >= 1


@pytest.mark.parametrize("source", [
    HASH + "float shade(vec2 uv) {\n    vec2 i = floor(4.0 * uv), f = fract(4.0 * uv);\n"
    "    f = f * f * (3.0 - 2.0 * f);\n    return mix(mix(h(i), h(i + vec2(1, 0)), f.x),\n"
    "               mix(h(i + vec2(0, 1)), h(i + vec2(1)), f.x), f.y);\n}",  # value noise
    "float shade(vec2 uv) {\n    return fract(sin(uv.s * 40.0) * 43758.5);\n}",  # continuous
    "float shade(vec2 uv) {\n    return floor(4.0 * uv.s) * 0.25;\n}",  # a quantizer itself
])
def test_not_a_cell_function(source):
    shader = from_source(source, "other.glsl")
    assert "cells" not in candidates(shader.root).values()


def test_radius_keeps_the_copies_bounded():
    assert [radius_for(k) for k in (1, 2, 3)] == [3, 2, 1]
    assert all((2 * radius_for(k) + 1) ** k <= MAX_EVALUATIONS for k in (1, 2, 3))


def _spanned(kernel: str, radius: int) -> float:
    """The largest width (in cells) whose kernel stays inside the window of ``radius``."""
    reach = {"gauss": 5.0, "box": SQRT3, "tent": SQRT6}[kernel]
    return radius / reach


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", CASES)
def test_blur_matches_the_exact_reference(name, kernel):
    source, axes = CASES[name]
    shader = from_source(source, f"{name}.glsl")
    root = bandlimit(shader.root, "all", kernel).root
    uv = _points()
    top = _spanned(kernel, radius_for(len(axes))) / max(abs(a) for a, *_ in axes)
    for sigma in (0.02 * top, 0.3 * top, top):
        got = evaluate_ir(root, {"uv": uv, "sigma": np.full((len(uv), 2), sigma, np.float32),
                                 "sigma_st": np.zeros(len(uv), np.float32)})
        want = _reference(shader, axes, uv, sigma, kernel)
        np.testing.assert_allclose(got, want, atol=2e-4, err_msg=f"{name} {kernel} {sigma}")


@pytest.mark.parametrize("name", CASES)
def test_limits(name):
    """w -> 0: the shader's own value; w -> oo: the mean over the window's cells (a periodic
    one's, over its period: 4 cells per axis hold every period it is looked for with)."""
    source, axes = CASES[name]
    shader = from_source(source, f"{name}.glsl")
    root = bandlimit(shader.root, "all", "gauss").root
    uv = _points()
    zero = np.zeros(len(uv), np.float32)
    sharp = evaluate_ir(root, {"uv": uv, "sigma": np.zeros((len(uv), 2), np.float32),
                               "sigma_st": zero})
    np.testing.assert_array_equal(sharp, evaluate_ir(shader.root, {"uv": uv}))
    r = radius_for(len(axes))
    wide = evaluate_ir(root, {"uv": uv, "sigma": np.full((len(uv), 2), 1e4, np.float32),
                              "sigma_st": zero})
    mean = np.zeros(len(uv))
    window = range(0, 4) if name in PERIODIC else range(-r, r + 1)
    offsets = list(itertools.product(window, repeat=len(axes)))
    for choice in offsets:
        point = uv.astype(np.float64).copy()
        for (a, b, offset, coord), o in zip(axes, choice):
            x = a * uv[:, coord] + b - offset
            point[:, coord] = (np.floor(x) + o + 0.5 + offset - b) / a
        mean += evaluate_ir(shader.root, {"uv": point.astype(np.float32)}) / len(offsets)
    np.testing.assert_allclose(wide, mean, atol=1e-4)


def test_equal_programs_give_equal_blurs():
    """The checker spelled with floats (an exact piecewise form) and with integers (a cell
    function, periodic, so the same form: clbl.bandlimit.cells.periodic_form) blur alike, on
    an axis-aligned footprint and on one along a diagonal."""
    floats = from_source("float shade(vec2 uv) {\n    return mod(floor(3.0 * uv.s) + "
                         "floor(3.0 * uv.t), 2.0) < 0.5 ? 0.9 : 0.1;\n}", "float.glsl")
    ints = from_source(CASES["Blender's integer checker"][0], "int.glsl")
    assert "piecewise" in candidates(floats.root).values()
    uv = _points(256)
    for sigma, rho in itertools.product((0.01, 0.05, 0.15), (0.0, 0.8)):
        inputs = {"uv": uv, "sigma": np.full((len(uv), 2), sigma, np.float32),
                  "sigma_st": np.full(len(uv), rho * sigma * sigma, np.float32)}
        a = evaluate_ir(bandlimit(floats.root, "all", "gauss").root, inputs)
        b = evaluate_ir(bandlimit(ints.root, "all", "gauss").root, inputs)
        np.testing.assert_allclose(a, b, atol=1e-3)


@pytest.mark.parametrize("name", CASES)
def test_exports_validate(name):
    shader = from_source(CASES[name][0], f"{name}.glsl")
    root = bandlimit(shader.root, "all", "tent").root
    checked = check_all(export_all(root, header="cells", targets=tuple(TARGETS)))
    assert len(checked) == 10


@pytest.mark.parametrize("body, kind", [
    ("return float((xi ^ yi) & 1);", "piecewise"),  # a parity: every second cell
    ("return float((xi + yi) % 3) * 0.5;", "cells"),  # C's % of a negative sum: no period
    ("return float((xi + yi) % int(n)) * 0.5;", "cells"),  # a uniform period: not fixed
])
def test_only_a_fixed_period_makes_a_cell_function_periodic(body, kind):
    from clbl.lang.conventions import SourceOptions

    source = ("uniform float n;\nfloat shade(vec2 uv) {\n    int xi = int(floor(3.0 * uv.s));\n"
              f"    int yi = int(floor(3.0 * uv.t));\n    {body}\n}}")
    shader = from_source(source, "p.glsl", SourceOptions(uniforms={"n": (2.0,)}))
    assert list(candidates(shader.root).values()) == [kind]
