"""The cell rule (clbl/bandlimit/lattice.py): a subprogram drawn on a lattice of cells,
integrated cell by cell over the footprint; its sites, the kernel restricted to a cell, its
accuracy against quadrature and a 16-point supersampler, the shader itself at a zero
footprint, and the search's fallback to it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from clbl.bandlimit import lattice
from clbl.bandlimit.local import _inverse_cdf
from clbl.bandlimit.transform import cell_shader
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.render import ShaderProgram
from clbl.shader import from_source

# value noise with a sin hash and a cubic fade, in the usual Shadertoy manner
VALUE_NOISE = """
float hash(vec2 p) { return fract(sin(dot(p, vec2(127.1, 311.7))) * 43758.5453); }
float shade(vec2 uv) {
    vec2 p = uv * 5.0;
    vec2 i = floor(p);
    vec2 f = fract(p);
    vec2 u = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1.0, 0.0)), u.x),
               mix(hash(i + vec2(0.0, 1.0)), hash(i + vec2(1.0, 1.0)), u.x), u.y);
}"""

# the same noise spelled otherwise: p − floor(p) for fract, the fade as a smoothstep
VALUE_NOISE_RESPELLED = """
float h(vec2 q) { return fract(43758.5453 * sin(q.x * 127.1 + q.y * 311.7)); }
float shade(vec2 uv) {
    vec2 p = 5.0 * uv;
    vec2 c = floor(p);
    vec2 u = smoothstep(0.0, 1.0, p - c);
    float bottom = mix(h(c), h(c + vec2(1.0, 0.0)), u.x);
    float top = mix(h(c + vec2(0.0, 1.0)), h(c + vec2(1.0, 1.0)), u.x);
    return mix(bottom, top, u.y);
}"""

FBM = """
float hash(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453); }
float noise(vec2 p) {
    vec2 i = floor(p); vec2 f = fract(p);
    vec2 u = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1.0, 0.0)), u.x),
               mix(hash(i + vec2(0.0, 1.0)), hash(i + vec2(1.0, 1.0)), u.x), u.y);
}
float shade(vec2 uv) {
    float v = 0.0, a = 0.5;
    vec2 p = uv * 3.0;
    for (int k = 0; k < 4; k++) { v += a * noise(p); p *= 2.03; a *= 0.5; }
    return v;
}"""


@pytest.mark.parametrize("kernel", ["box", "tent", "gauss"])
def test_the_kernel_restricted_to_a_cell_has_its_mass_mean_and_variance(kernel):
    uv = N.Input("uv", "vec2")
    mass, mean, var = lattice.restricted(kernel, B.component(uv, 0), B.component(uv, 1))
    bounds = np.float32([[-0.5, 0.7], [-3, 0.1], [0.2, 0.9], [-1.5, -0.2], [1.0, 2.0],
                         [-9, 9], [3.0, 4.0]])
    got = [evaluate_ir(e, {"uv": bounds}) for e in (mass, mean, var)]
    z = np.array([_inverse_cdf(kernel, u) for u in (np.arange(40000) + 0.5) / 40000])
    for i, (lo, hi) in enumerate(bounds):
        inside = z[(z >= lo) & (z < hi)]
        assert got[0][i] == pytest.approx(len(inside) / len(z), abs=2e-4)
        if len(inside) > 500:  # (a tail's few quadrature points say little of its mean)
            assert got[1][i] == pytest.approx(inside.mean(), abs=3e-3)
            assert got[2][i] == pytest.approx(inside.var(), abs=3e-3)
        elif not len(inside):  # (no mass: the middle of the cell, no spread)
            assert got[1][i] == pytest.approx((lo + hi) / 2) and got[2][i] == 0.0


def test_a_value_noise_is_one_site_of_two_axes_and_an_fbm_one_per_octave():
    noise = from_source(VALUE_NOISE)
    [(site, axes)] = lattice.sites(noise.root)
    assert site is noise.root and len(axes) == 2
    fbm = from_source(FBM)
    found = lattice.sites(fbm.root)
    assert len(found) == 4 and all(len(a) == 2 for _, a in found)
    assert all(site is not fbm.root for site, _ in found)  # each octave, not their sum


def test_a_shader_without_a_lattice_has_no_site():
    rings = from_source("float shade(vec2 uv) { return sin(10.0 * length(uv)); }")
    assert lattice.sites(rings.root) == []
    with pytest.raises(ValueError, match="no lattice"):
        cell_shader(rings.root, "tent")
    # a hash of a cell the pixel chose reads uv only through that choice: no axis of its own
    chosen = from_source("float shade(vec2 uv) { float c = uv.x < 0.5 ? 1.0 : 2.0; "
                         "return fract(sin(c * 12.7) * 43758.5); }")
    assert lattice.axes(chosen.root) == {}


def _footprints(n=400, seed=0, rho=0.0):
    rng = np.random.default_rng(seed)
    uv = rng.uniform(0.0, 8.0, (n, 2)).astype(np.float32)
    return uv


def _average(root, uv, s, kernel, n=24):
    """The footprint's average by an n × n product quadrature of the kernel (σ s per axis)."""
    g = np.array([_inverse_cdf(kernel, u) for u in (np.arange(n) + 0.5) / n]) * s
    total = 0.0
    for a in g:
        for b in g:
            total = total + evaluate_ir(root, {"uv": (uv + np.float32([a, b])).astype(
                np.float32)})
    return total / n ** 2


def _stratified(root, uv, s, kernel, seed=1):
    rng = np.random.default_rng(seed)
    total = 0.0
    for i in range(4):
        for j in range(4):
            u = (i + rng.uniform(size=len(uv))) / 4
            v = (j + rng.uniform(size=len(uv))) / 4
            z = np.stack([[_inverse_cdf(kernel, a) for a in u],
                          [_inverse_cdf(kernel, a) for a in v]], 1) * s
            total = total + evaluate_ir(root, {"uv": (uv + z).astype(np.float32)})
    return total / 16


def _cell_rule_against_16_spp(source: str, cells: float) -> tuple[float, float]:
    """(the cell rule's RMSE, a stratified 16-point supersampler's) against the footprint's
    average, for a shader of 5 cells a unit under a footprint of ``cells`` cells."""
    shader = from_source(source)
    rule = cell_shader(shader.root, "tent").root
    uv = _footprints()
    s = cells / 5.0
    truth = _average(shader.root, uv, s, "tent")
    x = {"uv": uv, "sigma": np.full((len(uv), 2), s, np.float32),
         "sigma_st": np.zeros(len(uv), np.float32)}
    error = np.sqrt(np.mean((evaluate_ir(rule, x) - truth) ** 2))
    sixteen = np.sqrt(np.mean((_stratified(shader.root, uv, s, "tent") - truth) ** 2))
    return error, sixteen


@pytest.mark.parametrize("cells", [0.1, 0.4, 1.0, 3.0])
def test_value_noise_is_closer_to_its_average_than_16_spp(cells):
    """Value noise (5 cells a unit) under footprints of 0.1 to 3 cells: the cell rule's error
    against the footprint's average is below a stratified 16-point supersampler's."""
    error, sixteen = _cell_rule_against_16_spp(VALUE_NOISE, cells)
    assert error < 0.8 * sixteen, (error, sixteen)


def test_a_zero_footprint_is_the_shader_itself_and_nothing_is_nan():
    shader = from_source(FBM)
    rule = cell_shader(shader.root, "tent").root
    rng = np.random.default_rng(3)
    uv = np.concatenate([rng.uniform(-50, 50, (200, 2)), np.float32([[0.0, 0.0], [1.0, 2.0]])
                         ]).astype(np.float32)  # (points on the cells' bounds too)
    n = len(uv)
    zero = {"uv": uv, "sigma": np.zeros((n, 2), np.float32), "sigma_st": np.zeros(n, np.float32)}
    np.testing.assert_array_equal(evaluate_ir(rule, zero), evaluate_ir(shader.root, {"uv": uv}))
    for s in (1e-6, 1e-3, 0.1, 10.0, 1e4):
        rho = rng.uniform(-0.99, 0.99, n)
        x = {"uv": uv, "sigma": np.full((n, 2), s, np.float32),
             "sigma_st": (rho * s * s).astype(np.float32)}
        got = evaluate_ir(rule, x)
        assert np.isfinite(got).all()
        assert got.min() >= -1e-3 and got.max() <= 1.0 + 1e-3  # an average of values in [0, 1]


def test_far_beyond_its_cells_an_octave_fades_to_its_mean():
    shader = from_source(VALUE_NOISE)
    rule = cell_shader(shader.root, "tent").root
    uv = _footprints(200, seed=4)
    x = {"uv": uv, "sigma": np.full((len(uv), 2), 50.0, np.float32),
         "sigma_st": np.zeros(len(uv), np.float32)}
    mean = lattice.measured_mean(shader.root)[0]
    assert 0.4 < mean < 0.6  # a hash in [0, 1)
    np.testing.assert_allclose(evaluate_ir(rule, x), mean, atol=2e-3)


def test_equal_programs_give_equal_rules():
    a = cell_shader(from_source(VALUE_NOISE).root, "tent").root
    b = cell_shader(from_source(VALUE_NOISE_RESPELLED).root, "tent").root
    uv = _footprints(300, seed=6)
    for s in (0.0, 0.02, 0.1, 0.5):
        x = {"uv": uv, "sigma": np.full((len(uv), 2), s, np.float32),
             "sigma_st": np.zeros(len(uv), np.float32)}
        np.testing.assert_allclose(evaluate_ir(a, x), evaluate_ir(b, x), atol=2e-3)


def test_the_rule_is_a_loop_the_targets_run_and_compile():
    from clbl.export.forms import export_all
    from clbl.export.validate import check_all
    from clbl.ir.loops import walk_all
    from clbl.render import ShaderProgram

    # (a mild hash: a sin hash's last bits differ between numpy's sin and OpenCL's)
    shader = from_source("vec3 shade(vec2 uv) { vec2 c = floor(uv * 4.0); vec2 f = fract(uv "
                         "* 4.0); float h = fract(sin(dot(c, vec2(0.137, 0.291))) * 3.7); "
                         "return vec3(h * f.x, f.y, h); }")
    root = cell_shader(shader.root, "tent").root
    loops = [e for e in walk_all(root) if isinstance(e, N.Loop)]
    assert len(loops) == 1 and loops[0].count == lattice.evaluations(2) - 1
    # the subprogram is printed twice (its first point is also its value at a zero footprint)
    sines = [e for e in walk_all(root) if isinstance(e, N.Call) and e.fn == "sin"]
    assert len(sines) == 2
    rng = np.random.default_rng(5)
    n = 128
    s = rng.uniform(0.0, 0.4, (n, 2)).astype(np.float32)
    x = {"uv": rng.uniform(-2, 2, (n, 2)).astype(np.float32), "sigma": s,
         "sigma_st": (rng.uniform(-0.9, 0.9, n) * s[:, 0] * s[:, 1]).astype(np.float32)}
    np.testing.assert_allclose(ShaderProgram(root).evaluate(x), evaluate_ir(root, x), atol=2e-4)
    files = export_all(root, "cells", ("glsl", "hlsl", "wgsl"))
    assert len(check_all(files)) >= 3


def test_bandlimit_cells_writes_and_reloads_the_rule(tmp_path):
    import json

    from click.testing import CliRunner

    from clbl.cli import main
    from clbl.experiments.results import load_result
    from clbl.shader import load

    source = tmp_path / "noise.glsl"
    source.write_text(VALUE_NOISE)
    out = tmp_path / "bl"
    result = CliRunner().invoke(main, ["bandlimit", str(source), "--cells", "--size", "32x32",
                                       "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["fallback_rule"] == "cells"
    assert metrics["rmse"]["bl"] < metrics["rmse"]["1spp"]
    assert load_result(out).root == cell_shader(load(source).root, "tent").root
    rings = tmp_path / "rings.glsl"
    rings.write_text("float shade(vec2 uv) { return sin(10.0 * length(uv)); }")
    bad = CliRunner().invoke(main, ["bandlimit", str(rings), "--cells", "-o", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "--cells" in bad.output and "Traceback" not in bad.output


def test_the_faded_local_rule_is_the_points_near_and_the_mean_far():
    from clbl.bandlimit.local import sampled

    shader = from_source(VALUE_NOISE)
    rule = lattice.faded(shader.root, 8, "tent")
    uv = _footprints(200, seed=7)
    n = len(uv)
    near = {"uv": uv, "sigma": np.full((n, 2), 1e-3, np.float32),
            "sigma_st": np.zeros(n, np.float32)}
    np.testing.assert_allclose(evaluate_ir(rule, near),
                               evaluate_ir(sampled(shader.root, 8, "tent"), near), atol=1e-5)
    zero = dict(near, sigma=np.zeros((n, 2), np.float32))
    np.testing.assert_array_equal(evaluate_ir(rule, zero), evaluate_ir(shader.root, {"uv": uv}))
    far = dict(near, sigma=np.full((n, 2), 50.0, np.float32))
    np.testing.assert_allclose(evaluate_ir(rule, far), lattice.measured_mean(shader.root)[0],
                               atol=2e-3)
    rings = from_source("float shade(vec2 uv) { return sin(10.0 * length(uv)); }")
    assert lattice.faded(rings.root, 8, "tent") is None


def test_the_fade_scale_takes_the_far_field_under_a_wider_footprint():
    """fade C: the window's mass under the footprint C²Σ, the points under Σ: the shader at a
    zero footprint, the mean sooner as C grows, the plain rule at C = 1."""
    shader = from_source(VALUE_NOISE)
    uv = _footprints(200, seed=3)
    n = len(uv)
    mean = lattice.measured_mean(shader.root)[0]
    zero = {"uv": uv, "sigma": np.zeros((n, 2), np.float32), "sigma_st": np.zeros(n, np.float32)}
    assert lattice.faded(shader.root, 8, "tent", 1.0) == lattice.faded(shader.root, 8, "tent")
    for fade in (2.0, 4.0):
        np.testing.assert_array_equal(evaluate_ir(lattice.faded(shader.root, 8, "tent", fade),
                                                  zero), evaluate_ir(shader.root, {"uv": uv}))
    mid = dict(zero, sigma=np.full((n, 2), 0.3, np.float32))  # a third of a cell
    off = [np.abs(evaluate_ir(lattice.faded(shader.root, 8, "tent", fade), mid) - mean).mean()
           for fade in (1.0, 2.0, 4.0, 64.0)]
    assert off[0] > off[1] > off[2] > off[3] and off[3] < 2e-3  # nearer the mean each time
    with pytest.raises(ValueError, match="fade scale must be a positive number"):
        lattice.faded(shader.root, 8, "tent", 0.0)


def test_the_fade_scale_as_a_kernel_parameter_is_the_rule_at_each_scale():
    """The search scores every fade scale of K points with one kernel, its scale a parameter
    (clbl.ga.search._Search._sample_count): each row is the rule at that scale."""
    from clbl.ga.search import FADE_SCALES
    from clbl.scene import view_set

    shader = from_source(VALUE_NOISE)
    uv = _footprints(200, seed=5)
    n = len(uv)
    inputs = {"uv": uv, "sigma": np.full((n, 2), 0.2, np.float32),
              "sigma_st": np.full(n, 0.01, np.float32)}
    param = lattice.faded(shader.root, 4, "tent", N.Param(0))
    for fade in FADE_SCALES:
        np.testing.assert_allclose(evaluate_ir(param, inputs, params=np.array([fade])),
                                   evaluate_ir(lattice.faded(shader.root, 4, "tent", fade),
                                               inputs), rtol=1e-6, atol=1e-7)
    views = list(view_set("paper", 24, 24))[:2]
    launch, read = ShaderProgram(param).launch_population(
        views, np.array([[c] for c in FADE_SCALES], np.float32))
    rows = read(launch())
    for fade, row in zip(FADE_SCALES, rows):
        one = ShaderProgram(lattice.faded(shader.root, 4, "tent", fade))
        launch, read = one.launch_population(views, np.zeros((1, 1), np.float32))
        np.testing.assert_allclose(row, read(launch())[0], atol=2e-6)


def test_a_wider_fade_is_taken_only_where_it_scores_clearly_better():
    """A fade scale above 1 shrinks more towards the mean: it must beat the same points at
    scale 1 by FADE_MARGIN, more than the fitting reference's noise."""
    from clbl.ga.search import FADE_MARGIN, _rule, _shrinks_for_nothing

    assert _rule("faded 8 x4") == ("faded", 8, 4.0) and _rule("faded 8") == ("faded", 8, 1.0)
    errors = {"faded 8": 0.100, "faded 8 x2": 0.100 * (1 - FADE_MARGIN / 3),
              "faded 8 x4": 0.100 * (1 - 2 * FADE_MARGIN), 8: 0.2}
    assert _shrinks_for_nothing("faded 8 x2", errors)
    assert not _shrinks_for_nothing("faded 8 x4", errors)
    assert not any(_shrinks_for_nothing(c, errors) for c in ("faded 8", 8, "cells"))


def test_a_wider_fade_never_ends_the_fallback_early():
    """A fade above 1 that reaches the target still waits for the costlier rules: the noisy
    fitting reference flatters a smooth mean most."""
    from clbl.ga.search import _ends_early

    assert _ends_early("faded 2", 0.01, 0.02) and _ends_early(2, 0.01, 0.02)
    assert _ends_early("cells", 0.01, 0.02) and _ends_early("split 4", 0.01, 0.02)
    assert not _ends_early("faded 2 x8", 0.01, 0.02)
    assert not _ends_early("faded 2", 0.03, 0.02)


def _fallen_back(monkeypatch, tmp_path) -> dict:
    """metrics.json of a quick search of VALUE_NOISE at 32² in which every fit loses the
    pattern, so that the search must fall back (docs/method.md §5, step 7)."""
    import dataclasses

    from clbl.experiments.config import experiment_from_dict
    from clbl.experiments.run import run_experiment
    from clbl.ga import population
    from clbl.ga.presets import preset

    monkeypatch.setattr(population.PopulationEvaluator, "contrast_losses",
                        lambda self, row, against=None: [
                            {"band": 0, "reference": 0.3, "image": 0.01}])
    quick = dataclasses.replace(preset("quick"), fit_restarts=1, fit_evals=5)
    monkeypatch.setattr("clbl.experiments.run.preset", lambda name: quick)
    source = tmp_path / "noise.glsl"
    source.write_text(VALUE_NOISE)
    config = experiment_from_dict({"shader": str(source), "scene": {"size": 32},
                                   "protocol": {"spp_truth": 128},
                                   "output": {"export_glsl": False}})
    return run_experiment(config, tmp_path / "out", show_progress=False)


def test_the_search_fallback_tries_the_cell_rules_and_its_result_reloads(monkeypatch, tmp_path):
    from clbl.bandlimit.transform import fallback_shader
    from clbl.experiments.results import ResultError, load_result
    from clbl.ga.search import FADE_SCALES, FALLBACK_SAMPLES

    data = _fallen_back(monkeypatch, tmp_path)
    fallback = data["search"]["fallback"]
    tried = list(fallback["replaced"]["sampled_errors"])
    # cheapest first (the shader's evaluations), the faded points (at each fade scale) before
    # the plain ones, the cell rule (12 evaluations in 2-D) before the points at 12
    order = [c for k in FALLBACK_SAMPLES for c in ["cells"] * (k == 12) + [f"faded {k}"] + [
        f"faded {k} x{f:g}" for f in FADE_SCALES[1:]] + [str(k)]]
    assert tried == order[:len(tried)] and len(tried) >= 2
    rule, fade = data["fallback_rule"], data["fade_scale"]
    assert rule == fallback["rule"] and rule in ("local", "faded", "cells")
    assert (fade in FADE_SCALES) == (rule == "faded") and fade == fallback.get("fade")
    chosen = {"cells": "cells", "local": str(data["local_samples"]),
              "faded": f"faded {data['local_samples']}" + (f" x{fade:g}" if fade != 1.0 else "")
              if fade else None}[rule]
    errors = fallback["replaced"]["sampled_errors"]
    kept = {c: e for c, e in errors.items() if c not in fallback["lost_the_pattern"]}
    assert chosen in kept and (chosen == tried[-1] or errors[chosen] == min(kept.values()))
    assert data["rmse"]["bl"] < data["rmse"]["1spp"]
    loaded = load_result(tmp_path / "out")
    assert loaded.root == fallback_shader(loaded.shader.root, rule, data["local_samples"],
                                          "tent", fade=fade or 1.0).root
    # a fade scale is a positive number, and only the faded rule's
    metrics = tmp_path / "out" / "metrics.json"
    for bad in ({"fallback_rule": "faded", "local_samples": 4, "fade_scale": -2.0},
                {"fallback_rule": "local", "local_samples": 4, "fade_scale": 2.0}):
        metrics.write_text(json.dumps(data | bad))
        with pytest.raises(ResultError, match="fade_scale"):
            load_result(tmp_path / "out")


def test_a_fallback_that_loses_the_pattern_is_not_taken(monkeypatch, tmp_path):
    """The faded and cell rules average towards a mean: where one loses the contrast the
    fitting reference keeps, the search does not return it (the plain points instead)."""
    from clbl.ga import population

    real = population.PopulationEvaluator.program_rows_scores

    def greyer(self, root, rows, against=None):
        lost = [{"band": 1, "reference": 0.2, "image": 0.05}] if against is not None else []
        # (better scored, but grey)
        return [(error * 0.5 if lost else error, lost)
                for error, _ in real(self, root, rows, against)]

    monkeypatch.setattr(population.PopulationEvaluator, "program_rows_scores", greyer)
    data = _fallen_back(monkeypatch, tmp_path)
    fallback = data["search"]["fallback"]
    assert data["fallback_rule"] == "local"
    assert {"faded 2", "cells"} & set(fallback["lost_the_pattern"])
    assert all(not c.isdigit() for c in fallback["lost_the_pattern"])


# clbl's own gradient noise, in octaves, spelled two ways: a builtin drawn on the unit cells of
# its argument is a lattice as much as a hand-written hash of floor(p) is
PNOISE_FBM = """
float shade(vec2 uv) {
    vec2 p = 2.0 * uv;
    float n = 0.0, amp = 0.5;
    for (int i = 0; i < 3; i++) { n += amp * pnoise(p); p = 2.0 * p + vec2(17.0, 31.0); amp *= 0.5; }
    return saturate(0.5 + n);
}"""
PNOISE_FBM_RESPELLED = """
float octave(vec2 q, float a) { return pnoise(vec2(q.x, q.y)) * a; }
float shade(vec2 uv) {
    float n = octave(uv * 2.0, 0.5) + octave(uv * 4.0 + vec2(17.0, 31.0), 0.25)
            + octave(uv * 8.0 + vec2(51.0, 93.0), 0.125);
    return clamp(n + 0.5, 0.0, 1.0);
}"""


def test_a_builtin_noise_is_a_lattice_one_site_an_octave():
    for source in (PNOISE_FBM, PNOISE_FBM_RESPELLED):
        shader = from_source(source)
        found = lattice.sites(shader.root)
        assert len(found) == 3 and all(len(a) == 2 for _, a in found), source
        assert all(site is not shader.root for site, _ in found)  # each octave, not their sum
    a = lattice.faded(from_source(PNOISE_FBM).root, 8, "tent")
    b = lattice.faded(from_source(PNOISE_FBM_RESPELLED).root, 8, "tent")
    uv = _footprints(300, seed=8)
    n = len(uv)
    for s in (0.0, 0.05, 0.3, 2.0, 50.0):
        x = {"uv": uv, "sigma": np.full((n, 2), s, np.float32), "sigma_st": np.zeros(n, np.float32)}
        np.testing.assert_allclose(evaluate_ir(a, x), evaluate_ir(b, x), atol=2e-4)
    far = {"uv": uv, "sigma": np.full((n, 2), 50.0, np.float32), "sigma_st": np.zeros(n, np.float32)}
    mean = lattice.measured_mean(from_source(PNOISE_FBM).root)[0]
    assert abs(mean - 0.5) < 0.02  # gradient noise has mean 0
    np.testing.assert_allclose(evaluate_ir(a, far), mean, atol=2e-3)


@pytest.mark.parametrize("cells", [0.1, 0.4, 1.0])
def test_a_builtin_noise_by_the_cell_rule_is_closer_to_its_average_than_16_spp(cells):
    error, sixteen = _cell_rule_against_16_spp(
        "float shade(vec2 uv) { return 0.5 + 0.5 * pnoise(uv * 5.0); }", cells)
    assert error < 0.8 * sixteen, (error, sixteen)
