"""The local sampling rule (clbl/bandlimit/local.py): a subprogram averaged over k fixed points
of the footprint's full covariance, exact for quadratics, the subprogram itself at a zero
footprint; and the search's fallback to it from a result worse than one sample."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from clbl.bandlimit.local import SAMPLE_COUNTS, can_sample, pattern, sampled
from clbl.bandlimit.transform import bandlimit, fallback_shader, sampled_shader
from clbl.ir.evaluate import evaluate_ir
from clbl.ir import nodes as N
from clbl.shader import from_source

QUADRATIC = """float shade(vec2 uv) {
    return 0.3 + uv.x * uv.x - 0.7 * uv.x * uv.y + 2.0 * uv.y * uv.y + 0.4 * uv.y;
}"""


@pytest.mark.parametrize("kernel", ["box", "tent", "gauss"])
@pytest.mark.parametrize("k", SAMPLE_COUNTS)
def test_the_pattern_has_the_kernels_mean_and_unit_covariance(k, kernel):
    z = np.array(pattern(k, kernel))
    assert z.shape == (k, 2)
    np.testing.assert_allclose(z.mean(axis=0), 0.0, atol=1e-12)
    np.testing.assert_allclose((z ** 2).mean(axis=0), 1.0, rtol=1e-12)
    if k >= 3:  # two points lie on a line: their axes cannot be uncorrelated
        assert abs((z[:, 0] * z[:, 1]).mean()) < 1e-12
    assert len({tuple(p) for p in z.round(9)}) == k  # distinct points
    if kernel != "gauss":  # inside the kernel's support (box √3, tent √6 half-widths)
        assert np.abs(z).max() < {"box": 3 ** 0.5, "tent": 6 ** 0.5}[kernel] * 1.5


def test_a_count_outside_two_to_eight_is_refused():
    for k in (0, 1, 9):
        with pytest.raises(ValueError, match="2 to 8 points"):
            pattern(k, "tent")


def _inputs(n=64, seed=0):
    rng = np.random.default_rng(seed)
    uv = rng.uniform(-2, 2, (n, 2)).astype(np.float32)
    s = rng.uniform(0.0, 0.3, n)
    t = rng.uniform(0.0, 0.3, n)
    rho = rng.uniform(-0.95, 0.95, n)
    return {"uv": uv, "sigma": np.stack([s, t], 1).astype(np.float32),
            "sigma_st": (rho * s * t).astype(np.float32)}


@pytest.mark.parametrize("k", range(3, 9))
@pytest.mark.parametrize("kernel", ["box", "tent", "gauss"])
def test_a_quadratic_is_exact_under_the_full_covariance(k, kernel):
    shader = from_source(QUADRATIC)
    x = _inputs()
    got = evaluate_ir(sampled(shader.root, k, kernel), x)
    u, v = x["uv"].astype(np.float64).T
    s, t = x["sigma"].astype(np.float64).T
    st = x["sigma_st"].astype(np.float64)
    # E of the quadratic under mean (u, v) and covariance [[s², st], [st, t²]]
    want = 0.3 + u * u + s * s - 0.7 * (u * v + st) + 2.0 * (v * v + t * t) + 0.4 * v
    np.testing.assert_allclose(got, want, atol=2e-5)


def test_a_zero_footprint_is_the_subprogram_itself():
    shader = from_source("float shade(vec2 uv) { return fract(sin(dot(floor(uv * 9.0), "
                         "vec2(12.9, 78.2))) * 4375.5); }")
    x = _inputs()
    x["sigma"][:] = 0.0
    x["sigma_st"][:] = 0.0
    for k in SAMPLE_COUNTS:
        np.testing.assert_array_equal(evaluate_ir(sampled(shader.root, k, "tent"), x),
                                      evaluate_ir(shader.root, x))


def test_more_points_come_closer_to_the_footprints_average():
    """sin(a·uv) under a Gaussian footprint has the closed form sin(a·μ)·exp(−aᵀΣa/2)."""
    shader = from_source("float shade(vec2 uv) { return sin(7.0 * uv.x + 4.0 * uv.y); }")
    x = _inputs(256, seed=3)
    u, v = x["uv"].astype(np.float64).T
    s, t = x["sigma"].astype(np.float64).T
    st = x["sigma_st"].astype(np.float64)
    var = 49 * s * s + 16 * t * t + 56 * st
    want = np.sin(7 * u + 4 * v) * np.exp(-var / 2)
    errors = [np.sqrt(np.mean((evaluate_ir(sampled(shader.root, k, "gauss"), x) - want) ** 2))
              for k in (2, 4, 8)]
    point = np.sqrt(np.mean((np.sin(7 * u + 4 * v) - want) ** 2))
    assert errors[0] < point and errors[2] < errors[1] < errors[0]


def test_only_uv_moves():
    moves = from_source("float shade(vec2 uv) { return fract(uv.x * 5.0); }")
    fixed = from_source("float shade(vec2 uv, vec3 position) { return fract(uv.x * 5.0 + "
                        "position.y); }")
    assert can_sample(moves.root) and not can_sample(fixed.root)
    with pytest.raises(ValueError, match="other than uv"):
        sampled_shader(fixed.root, 4, "tent")
    # a replaced node that reads the position keeps its closed form
    assert bandlimit(fixed.root, "all", "tent", samples=4).root == bandlimit(
        fixed.root, "all", "tent").root


def test_replaced_nodes_can_take_the_rule_in_place_of_their_closed_form():
    shader = from_source("float shade(vec2 uv) { return step(0.5, fract(uv.x * 3.0)) * "
                         "fract(uv.y * 2.0); }")
    x = _inputs()
    closed = bandlimit(shader.root, "all", "tent").root
    local = bandlimit(shader.root, "all", "tent", samples=5).root
    assert local != closed
    with pytest.raises(ValueError, match="2 to 8 points"):
        bandlimit(shader.root, "all", "tent", samples=12)
    # at a footprint of zero every version is the shader
    x["sigma"][:] = 0.0
    x["sigma_st"][:] = 0.0
    np.testing.assert_allclose(evaluate_ir(local, x), evaluate_ir(shader.root, x), atol=1e-6)


def test_the_search_falls_back_to_the_rule_rather_than_return_a_worse_shader(monkeypatch,
                                                                             tmp_path):
    from clbl.experiments.config import experiment_from_dict
    from clbl.experiments.results import load_result
    from clbl.experiments.run import run_experiment
    from clbl.ga import search as search_module
    from clbl.ga.presets import preset

    real = search_module._Search._dishonest
    calls = []

    def worse_once(self):
        calls.append(1)
        return "is worse (forced)" if len(calls) == 1 else real(self)

    monkeypatch.setattr(search_module._Search, "_dishonest", worse_once)
    quick = dataclasses.replace(preset("quick"), fit_restarts=1, fit_evals=5)
    monkeypatch.setattr("clbl.experiments.run.preset", lambda name: quick)
    config = experiment_from_dict({"shader": "shaders/checker.glsl", "scene": {"size": 32},
                                   "protocol": {"spp_truth": 128},
                                   "output": {"export_glsl": False}})
    data = run_experiment(config, tmp_path, show_progress=False)
    k, rule = data["local_samples"], data["fallback_rule"]
    assert data["chosen"] == [] and rule in ("local", "faded", "cells")
    assert k in search_module.FALLBACK_SAMPLES or rule == "cells"
    assert data["search"]["fallback"]["reason"] == "is worse (forced)"
    assert data["search"]["fallback"]["samples"] == k
    for key in ("rmse", "rmse_heldout"):  # the sampled shader is better than one sample
        assert data[key]["bl"] < data[key]["1spp"]
    # the result directory reloads as the same sampled shader (clbl export)
    loaded = load_result(tmp_path)
    shader = loaded.shader
    assert loaded.root == fallback_shader(shader.root, rule, k, "tent").root
    assert ("local sampling rule" if rule != "cells" else "cell rule") in (
        tmp_path / "index.html").read_text()


def test_the_search_kernel_holds_each_nodes_sampled_copy_behind_a_switch():
    """One switchable shader: a node's local switch on gives what bandlimit(samples=) gives, and
    the specialized result of that genome is the same shader (so a search's choice is what it
    scored)."""
    from clbl.bandlimit.local import SEARCH_SAMPLES
    from clbl.bandlimit.transform import sampled_sites, specialize, switchable

    shader = from_source("float shade(vec2 uv) { return step(0.5, fract(uv.x * 3.0)) + "
                         "fract(uv.y * 2.0) * 0.5; }")
    sw = switchable(shader.root, "tent", sampled=True)
    assert set(sw.local) == set(sw.sites) and sw.param_count == max(sw.local.values()) + 1
    x = _inputs()
    site = sw.sites[0]
    params = np.zeros(sw.param_count)
    params[sw.local[site]] = 1.0
    genome = [True] * len(sw.sites)
    assert sampled_sites(genome, sw, params) == {site: SEARCH_SAMPLES}
    params[:len(genome)] = 1.0
    want = specialize(shader.root, genome, sw, params, "tent").root
    np.testing.assert_allclose(evaluate_ir(sw.root, x, params=params), evaluate_ir(want, x),
                               atol=1e-6)
    # without the switch, the node's closed form
    params[sw.local[site]] = 0.0
    closed = specialize(shader.root, genome, sw, params, "tent").root
    np.testing.assert_allclose(evaluate_ir(sw.root, x, params=params), evaluate_ir(closed, x),
                               atol=1e-6)
    assert not np.allclose(evaluate_ir(want, x), evaluate_ir(closed, x), atol=1e-3)


def test_a_result_with_sampled_nodes_reloads_as_the_same_shader(tmp_path):
    import json

    from clbl.bandlimit.local import SEARCH_SAMPLES
    from clbl.bandlimit.transform import candidates, coefficient_count, fitted
    from clbl.experiments.results import ResultError, load_result, record_source
    from clbl.shader import load

    shader = load("shaders/checker.glsl")
    (site,) = candidates(shader.root)
    coefficients = {site: [0.0, 1.0, 1.0] * (coefficient_count(shader.root, site) // 3)}
    metrics = {"kernel": "tent", "chosen": [site], "search_widths": ["dataflow", "local"],
               "coefficients": {str(site): coefficients[site]},
               "sampled": {str(site): SEARCH_SAMPLES}}
    metrics |= record_source(tmp_path, "shaders/checker.glsl", shader)
    (tmp_path / "metrics.json").write_text(json.dumps(metrics))
    want = fitted(shader.root, [site], "tent", coefficients, samples={site: SEARCH_SAMPLES})
    assert load_result(tmp_path).root == want.root
    for bad in ({str(site): 12}, {"99": 4}, [4]):
        (tmp_path / "metrics.json").write_text(json.dumps(metrics | {"sampled": bad}))
        with pytest.raises(ResultError, match="sampled"):
            load_result(tmp_path)


def test_the_points_are_a_loop_the_targets_run_and_compile():
    """The k points run as a loop that stays a loop: the printed shader holds the subprogram
    once (twice: the first point is also its value at a zero footprint), the OpenCL render
    agrees with numpy, and the exports compile."""
    from clbl.export.forms import export_all
    from clbl.export.validate import check_all
    from clbl.ir import nodes as N
    from clbl.ir.loops import walk_all
    from clbl.render import ShaderProgram

    # (a mild hash: a sin hash's last bits differ between numpy's sin and OpenCL's)
    shader = from_source("vec3 shade(vec2 uv) { vec2 c = floor(uv * 4.0); float h = fract("
                         "sin(dot(c, vec2(0.137, 0.291))) * 3.7); "
                         "return vec3(h, fract(uv * 3.0)); }")
    root = sampled_shader(shader.root, 6, "tent").root
    loops = [e for e in walk_all(root) if isinstance(e, N.Loop)]
    assert len(loops) == 1 and loops[0].count == 5
    # (the shader's own sin, not the pattern's turn)
    sines = [e for e in walk_all(root) if isinstance(e, N.Call) and e.fn == "sin"
             and e.site is not None]
    assert len(sines) == 2
    x = _inputs(128, seed=5)
    np.testing.assert_allclose(ShaderProgram(root).evaluate(x), evaluate_ir(root, x), atol=2e-4)
    files = export_all(root, "sampled", ("glsl", "hlsl", "wgsl"))
    assert len(check_all(files)) >= 3


def test_a_sampled_loop_is_named_the_same_in_every_process():
    """The loop's owner is a structural fingerprint, not an id or a salted hash: the same shader
    band-limited in another process is the same IR (the printed kernel, the compile cache)."""
    import os
    import subprocess
    import sys

    from clbl.bandlimit.local import digest

    code = ("from clbl.shader import from_source; from clbl.bandlimit.local import digest; "
            f"print(digest(from_source({QUADRATIC!r}).root))")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True, env=dict(os.environ, PYTHONHASHSEED="123"))
    assert other.stdout.strip() == digest(from_source(QUADRATIC).root)
    assert digest(from_source(QUADRATIC).root) != digest(from_source(
        QUADRATIC.replace("0.3", "0.4")).root)


def test_the_pattern_turns_from_pixel_to_pixel():
    """Neighbouring pixels, a footprint apart, turn their points far apart (so that detail finer
    than the points is noise, not bands); a pixel's turn is a rotation: its points keep mean 0
    and covariance I."""
    from clbl.bandlimit.local import turn

    n = 64
    sigma = np.full((n, 2), 0.01, np.float32)
    uv = np.stack([0.37 + 0.01 * np.arange(n), np.full(n, 5.2)], 1).astype(np.float32)
    x = {"uv": uv, "sigma": sigma}
    c, s = (evaluate_ir(v, x) for v in turn())
    np.testing.assert_allclose(c * c + s * s, 1.0, atol=1e-5)
    angles = np.sort(np.mod(np.arctan2(s, c), 2 * np.pi))
    gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * np.pi]))
    assert gaps.max() < np.pi / 4  # spread around the circle
    assert np.all(np.abs(np.diff(np.arctan2(s, c))) > 1e-3)  # no two neighbours alike


def test_the_search_kernel_samples_the_smallest_subprograms_within_its_budget():
    """Nested sites copy the same nodes again: the kernel keeps sampled copies of the smallest
    subprograms while they add at most SAMPLED_BUDGET times the shader's nodes."""
    from clbl.bandlimit.transform import (SAMPLED_BUDGET, candidates, samplable_sites,
                                          search_order)
    from clbl.ir.mapper import walk
    from clbl.shader import load

    shader = load("tests/conventions/shadertoy/fbm_clouds.glsl")
    sites = list(search_order(shader.root, candidates(shader.root)))
    kept = samplable_sites(shader.root, sites)
    assert kept and len(kept) < len(sites)
    sizes = {}
    for e in walk(shader.root):
        if getattr(e, "site", None) in kept and not isinstance(e, N.Op):
            sizes[e.site] = sizes.get(e.site, 0) + len(walk(e))
    assert sum(sizes.values()) <= SAMPLED_BUDGET * len(walk(shader.root))


def test_bandlimit_samples_gives_replaced_nodes_the_rule_and_reloads(tmp_path):
    import json

    from click.testing import CliRunner

    from clbl.cli import main
    from clbl.experiments.results import load_result
    from clbl.shader import load

    out = tmp_path / "bl"
    result = CliRunner().invoke(main, ["bandlimit", "shaders/checker.glsl", "--samples", "5",
                                       "--size", "32x32", "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["samples"] == 5 and metrics["rmse"]["bl"] < metrics["rmse"]["1spp"]
    shader = load("shaders/checker.glsl")
    assert load_result(out).root == bandlimit(shader.root, "all", "tent", samples=5).root
    bad = CliRunner().invoke(main, ["bandlimit", "shaders/checker.glsl", "--samples", "9",
                                    "-o", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "--samples" in bad.output


def test_the_cli_says_when_the_result_is_the_sampled_shader(monkeypatch, tmp_path):
    import json

    from click.testing import CliRunner

    from clbl.bandlimit.transform import describe_fallback
    from clbl.cli import main
    from clbl.ga import population

    monkeypatch.setattr(population.PopulationEvaluator, "contrast_losses",
                        lambda self, row, against=None: [
                            {"band": 0, "reference": 0.3, "image": 0.01}])
    out = tmp_path / "s"
    result = CliRunner().invoke(main, ["search", "shaders/checker.glsl", "--size", "32",
                                       "-o", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "metrics.json").read_text())
    what = describe_fallback(data["fallback_rule"], data["local_samples"])
    assert f"{what}; search" in result.output
    assert "note: the searched result lost the pattern" in result.output
