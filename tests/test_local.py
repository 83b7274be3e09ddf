"""The local sampling rule (clbl/bandlimit/local.py): a subprogram averaged over k fixed points
of the footprint's full covariance, exact for quadratics, the subprogram itself at a zero
footprint; and the search's fallback to it from a result worse than one sample."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from clbl.bandlimit.local import (SAMPLE_COUNTS, can_sample, pattern, residual, sampled, split,
                                  split_share)
from clbl.bandlimit.transform import bandlimit, fallback_shader, sampled_shader, split_shader
from clbl.codegen.opencl import program_source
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


def test_a_count_outside_two_to_sixteen_is_refused():
    for k in (0, 1, 17):
        with pytest.raises(ValueError, match="2 to 16 points"):
            pattern(k, "tent")


def _inputs(n=64, seed=0):
    rng = np.random.default_rng(seed)
    uv = rng.uniform(-2, 2, (n, 2)).astype(np.float32)
    s = rng.uniform(0.0, 0.3, n)
    t = rng.uniform(0.0, 0.3, n)
    rho = rng.uniform(-0.95, 0.95, n)
    return {"uv": uv, "sigma": np.stack([s, t], 1).astype(np.float32),
            "sigma_st": (rho * s * t).astype(np.float32)}


@pytest.mark.parametrize("k", SAMPLE_COUNTS[1:])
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
    with pytest.raises(ValueError, match="2 to 16 points"):
        bandlimit(shader.root, "all", "tent", samples=17)
    # at a footprint of zero every version is the shader
    x["sigma"][:] = 0.0
    x["sigma_st"][:] = 0.0
    np.testing.assert_allclose(evaluate_ir(local, x), evaluate_ir(shader.root, x), atol=1e-6)


def _forced_to_fall_back(monkeypatch, config: dict, out, check: str = "_dishonest") -> dict:
    """metrics.json of a quick search (one short fit) of ``config`` at 32² whose first final
    evaluation is made to say, by ``check``, that the result is worse than one sample
    (``_dishonest``) or than 16 samples (``_behind_baseline``), so that it falls back."""
    from clbl.experiments.config import experiment_from_dict
    from clbl.experiments.run import run_experiment
    from clbl.ga import search as search_module
    from clbl.ga.presets import preset

    real = getattr(search_module._Search, check)
    calls = []

    def worse_once(self):
        calls.append(1)
        return "is worse (forced)" if len(calls) == 1 else real(self)

    monkeypatch.setattr(search_module._Search, check, worse_once)
    quick = dataclasses.replace(preset("quick"), fit_restarts=1, fit_evals=5)
    monkeypatch.setattr("clbl.experiments.run.preset", lambda name: quick)
    config = experiment_from_dict({"scene": {"size": 32}, "protocol": {"spp_truth": 128},
                                   "output": {"export_glsl": False}} | config)
    return run_experiment(config, out, show_progress=False)


def test_the_search_falls_back_to_the_rule_rather_than_return_a_worse_shader(monkeypatch,
                                                                             tmp_path):
    from clbl.experiments.results import load_result
    from clbl.ga import search as search_module

    data = _forced_to_fall_back(monkeypatch, {"shader": "shaders/checker.glsl"}, tmp_path)
    k, rule = data["local_samples"], data["fallback_rule"]
    assert rule in ("local", "faded", "cells", "split")
    # (a split keeps the searched nodes inside its points; the other rules replace them)
    assert (data["chosen"] != []) == (rule == "split")
    assert k in search_module.FALLBACK_SAMPLES or rule == "cells"
    assert data["search"]["fallback"]["reason"] == "is worse (forced)"
    assert data["search"]["fallback"]["samples"] == k
    for key in ("rmse", "rmse_heldout"):  # the sampled shader is better than one sample
        assert data[key]["bl"] < data[key]["1spp"]
    # the result directory reloads as the same sampled shader (clbl export)
    loaded = load_result(tmp_path)
    assert program_source(loaded.root) == (tmp_path / "bandlimited.cl").read_text()
    assert {"cells": "cell rule", "split": "split rule"}.get(rule, "local sampling rule") in (
        tmp_path / "index.html").read_text()


@pytest.mark.parametrize("pays", [True, False])
def test_a_result_behind_16_spp_on_the_truth_falls_back_only_where_that_pays(monkeypatch,
                                                                            tmp_path, pays):
    """On the final evaluation a result further from the ground truth than 16 spp on the
    training views is offered the fallbacks again; the fallback is kept only where its own
    training RMSE is FALLBACK_MARGIN below the result's (_pays), else the result and its
    evaluations come back and ``fallback_declined`` says what was tried."""
    from clbl.ga import search as search_module

    monkeypatch.setattr(search_module, "_pays", lambda fallback, result: pays)
    data = _forced_to_fall_back(monkeypatch, {"shader": "shaders/checker.glsl"}, tmp_path,
                                "_behind_baseline")
    search = data["search"]
    tried = search["fallback"] if pays else search["fallback_declined"]
    assert tried["reason"] == "is worse (forced)"
    before = tried["replaced"]["rmse"]  # the result's training RMSE when it was tried
    if pays:
        assert data["fallback_rule"] == tried["rule"] and search["fallback_declined"] is None
        assert data["rmse"]["bl"] != before
    else:
        # the searched result, its closed forms and its figures, as they were
        assert data["fallback_rule"] is None and search["fallback"] is None
        assert data["chosen"] != [] and data["rmse"]["bl"] == before
        assert data["rmse_heldout"]["bl"] == tried["replaced"]["rmse_heldout"]
        assert tried["rmse_fallback"] != before


def test_the_ladder_a_result_was_offered_is_scored_once(monkeypatch, tmp_path):
    """A result the fitting reference finds short, whose fallbacks did not pay, is offered
    them again where the truth finds it behind 16 spp: the same ladder on the same reference,
    remembered, not compiled and scored again."""
    from clbl.ga import search as search_module

    monkeypatch.setattr(search_module, "_short", lambda error, target: True)
    monkeypatch.setattr(search_module, "_ends_early", lambda choice, error, target: True)
    monkeypatch.setattr(search_module, "_pays", lambda fallback, result: False)
    real, calls = search_module._Search._ladder_of, []

    def counted(self, target):
        calls.append(target)
        return real(self, target)

    monkeypatch.setattr(search_module._Search, "_ladder_of", counted)
    data = _forced_to_fall_back(monkeypatch, {"shader": "shaders/checker.glsl"}, tmp_path,
                                "_behind_baseline")
    declined = data["search"]["fallback_declined"]
    assert declined["reason"] == "is worse (forced)" and len(calls) == 1
    assert declined["replaced"]["sampled_errors"]  # (what the one ladder scored)


def test_ctrl_c_in_a_fallbacks_evaluation_keeps_the_result_as_it_was_evaluated(monkeypatch,
                                                                              tmp_path):
    """Ctrl-C while the fallback is rendered leaves the searched result with its own
    figures, marked interrupted: never the fallback's shader beside the result's RMSE."""
    from clbl.ga import search as search_module

    real, calls = search_module.evaluate, []

    def cut_at_the_third(*args, **kwargs):
        calls.append(1)
        if len(calls) == 3:  # (training and held-out of the result came first)
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(search_module, "evaluate", cut_at_the_third)
    data = _forced_to_fall_back(monkeypatch, {"shader": "shaders/checker.glsl"}, tmp_path,
                                "_behind_baseline")
    assert len(calls) == 3 and data["interrupted"]
    assert data["fallback_rule"] is None and data["search"]["fallback"] is None
    assert data["chosen"] != []


SINE = "float shade(vec2 uv) { return sin(7.0 * uv.x + 4.0 * uv.y); }"


def test_the_residual_is_the_program_under_the_rest_of_the_footprint():
    bl = bandlimit(from_source(SINE).root, "all", "tent", "gradient").root
    x = _inputs(seed=4)
    rest = x | {"sigma": x["sigma"] * np.float32(0.5 ** 0.5), "sigma_st": x["sigma_st"] * 0.5}
    np.testing.assert_allclose(evaluate_ir(residual(bl, 0.5), x), evaluate_ir(bl, rest),
                               atol=1e-6)


@pytest.mark.parametrize("k", SAMPLE_COUNTS)
def test_the_split_of_an_exact_closed_form_beats_the_points(k):
    """Under the Gaussian, sin(a·uv) has an exact closed form, sin(a·μ)·e^(−aᵀΣa/2); split
    between k points and that closed form, the error is the k-point quadrature's of a function
    already blurred by the rest of the footprint, below the points' own at every k."""
    shader = from_source(SINE)
    x = _inputs(400, seed=3)
    u, v = x["uv"].astype(np.float64).T
    s, t = x["sigma"].astype(np.float64).T
    exact = np.sin(7 * u + 4 * v) * np.exp(-(49 * s * s + 56 * x["sigma_st"] + 16 * t * t) / 2)
    bl = bandlimit(shader.root, "all", "gauss", "gradient").root
    np.testing.assert_allclose(evaluate_ir(bl, x), exact, atol=1e-5)  # (the premise)

    def rms(e):
        return float(np.sqrt(np.mean((evaluate_ir(e, x) - exact) ** 2)))
    points, splits = rms(sampled(shader.root, k, "gauss")), rms(split(bl, k, "gauss"))
    # (the points carry 1 − 1/k of the footprint, so as k grows the split nears the points)
    assert splits < (0.5 if k <= 4 else 0.8 if k <= 8 else 0.9) * points


@pytest.mark.parametrize("kernel", ["box", "tent", "gauss"])
def test_a_split_keeps_a_share_of_the_closed_forms_error_and_the_shader_at_zero(kernel):
    """A quadratic's closed forms miss what is linear in Σ (its unreplaced products); the
    split's points carry α² = 1 − 1/k of Σ exactly (from 3 points), so its error is the closed
    forms' over k.  At a zero footprint it is the shader."""
    shader = from_source(QUADRATIC)
    bl = bandlimit(shader.root, "all", kernel).root
    x = _inputs()
    u, v = x["uv"].astype(np.float64).T
    s, t = x["sigma"].astype(np.float64).T
    st = x["sigma_st"].astype(np.float64)
    want = 0.3 + u * u + s * s - 0.7 * (u * v + st) + 2.0 * (v * v + t * t) + 0.4 * v
    closed = evaluate_ir(bl, x) - want
    assert np.abs(closed).max() > 1e-2
    for k in range(3, 9):
        assert split_share(k) == 1 - 1 / k
        np.testing.assert_allclose(evaluate_ir(split(bl, k, kernel), x) - want, closed / k,
                                   atol=2e-5)
    zero = x | {"sigma": np.zeros_like(x["sigma"]), "sigma_st": np.zeros_like(x["sigma_st"])}
    np.testing.assert_array_equal(evaluate_ir(split(bl, 4, kernel), zero),
                                  evaluate_ir(shader.root, zero))


def test_a_split_takes_a_band_limited_result():
    shader = from_source(SINE)
    with pytest.raises(ValueError, match="replaces no node"):
        split_shader(shader.root, 4, "tent")
    with pytest.raises(ValueError, match="takes a band-limited result"):
        fallback_shader(shader.root, "split", 4, "tent")


def test_bandlimit_split_writes_the_split_shader_and_reloads(tmp_path):
    import json

    from click.testing import CliRunner

    from clbl.cli import main
    from clbl.experiments.results import load_result
    from clbl.shader import load

    out = tmp_path / "bl"
    result = CliRunner().invoke(main, ["bandlimit", "shaders/ridges.glsl", "--split", "4",
                                       "--widths", "gradient", "--size", "32", "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["split"] == 4 and metrics["rmse"]["bl"] < metrics["rmse"]["1spp"]
    root = load("shaders/ridges.glsl").root
    want = split_shader(bandlimit(root, "all", "tent", "gradient").root, 4, "tent").root
    assert load_result(out).root == want
    bad = CliRunner().invoke(main, ["bandlimit", "shaders/ridges.glsl", "--split", "4",
                                    "--replace", "none", "-o", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "--split" in bad.output and "Traceback" not in bad.output


def test_the_search_falls_back_to_its_result_split_where_its_closed_forms_are_good(
        monkeypatch, tmp_path):
    """A nested sine whose gradient widths are good but short: forced to fall back, the search
    takes its own result split between points and closed forms (cheaper and closer than the
    points alone), keeps its nodes and fitted widths in metrics.json, and reloads to the same
    shader."""
    from clbl.experiments.results import load_result

    source = tmp_path / "waves.glsl"
    source.write_text("float shade(vec2 uv) {\n"
                      "    float v = sin(uv.x * 3.0) + sin(uv.y * 2.0 + sin(uv.x * 1.3));\n"
                      "    return 0.5 + 0.5 * sin(3.0 * v);\n}\n")
    out = tmp_path / "out"
    data = _forced_to_fall_back(monkeypatch, {"shader": str(source),
                                              "search": {"widths": ["gradient"]}}, out)
    fallback = data["search"]["fallback"]
    errors = fallback["replaced"]["sampled_errors"]
    assert data["fallback_rule"] == "split" and data["chosen"] and data["coefficients"]
    k = data["local_samples"]
    assert errors[f"split {k}"] < min(e for c, e in errors.items() if c.isdigit())
    assert data["rmse"]["bl"] < data["rmse"]["searched"]
    assert program_source(load_result(out).root) == (out / "bandlimited.cl").read_text()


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
    for bad in ({str(site): 17}, {"99": 4}, [4]):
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
    bad = CliRunner().invoke(main, ["bandlimit", "shaders/checker.glsl", "--samples", "17",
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


# a colour ramp of octaves of noise: each channel is a candidate of its own
COLOUR_NOISE = """vec3 shade(vec2 uv) {
    float n = 0.5 + 0.5 * pnoise(3.0 * uv) + 0.25 * pnoise(7.0 * uv + vec2(3.0, 1.0));
    vec3 c = mix(vec3(0.1, 0.2, 0.5), vec3(0.9, 0.8, 0.3), smoothstep(0.3, 0.5, n));
    return mix(c, vec3(0.7, 0.2, 0.1), smoothstep(0.55, 0.7, n));
}"""


def test_the_rule_at_several_nodes_is_one_loop_their_shared_subprogram_once(monkeypatch):
    """Replaced nodes that each take the rule at the same points (a colour's channels) are one
    loop (clbl.ir.fusion.fuse): the noise they share is evaluated once a point, not once a
    channel, and the values are those of the loops apart."""
    from clbl.bandlimit import local
    from clbl.ir.loops import walk_all

    shader = from_source(COLOUR_NOISE)
    fused = bandlimit(shader.root, "all", "tent", samples=8).root
    monkeypatch.setattr(local, "sampled_together", lambda root: root)
    apart = bandlimit(shader.root, "all", "tent", samples=8).root

    def count(root, kind):
        return sum(1 for e in walk_all(root) if kind(e))
    is_loop = lambda e: isinstance(e, N.Loop)  # noqa: E731
    is_noise = lambda e: isinstance(e, N.Call) and e.fn == "pnoise"  # noqa: E731
    separate = [e for e in walk_all(apart) if is_loop(e)]
    assert len(separate) >= 2 and count(fused, is_loop) == 1
    [loop] = [e for e in walk_all(fused) if is_loop(e)]
    # one counter, and the accumulators of every loop apart
    assert loop.states == sum(m.states - 1 for m in separate) + 1
    # the two octaves once in the loop's body, not once a loop
    assert count(apart, is_noise) - count(fused, is_noise) == 2 * (len(separate) - 1)
    x = _inputs(128, seed=3)
    np.testing.assert_array_equal(evaluate_ir(fused, x), evaluate_ir(apart, x))
    assert len(program_source(fused)) < len(program_source(apart))


def test_loops_that_read_one_another_are_not_fused():
    from clbl.ir import build as B
    from clbl.ir import loops

    def counted(tag, init, scale):
        owner = ("local", 4, "tent", 1.0, tag)
        i, acc = N.LoopVar(owner, 0, "float"), N.LoopVar(owner, 1, "float")
        step = B.add(i, B.f(1.0))
        uv = B.component(N.Input("uv", "vec2"), 0)
        loop = loops.close(owner, [B.f(0.0), init], [step, B.add(acc, B.mul(B.mul(step, uv),
                                                                              B.f(scale)))],
                           N.Const(False, "bool"), 3)
        return N.LoopOut(loop, 1, "float")

    from clbl.bandlimit.local import same_points
    from clbl.ir.fusion import fuse

    a = counted("a", B.f(1.0), 1.0)
    b = counted("b", a, 2.0)  # starts where a ends
    c = counted("c", B.f(0.0), 3.0)
    root = B.add(B.add(a, b), c)
    fused = fuse(root, same_points)
    found = [e for e in loops.walk_all(fused) if isinstance(e, N.Loop)]
    assert len(found) == 2  # a with c; b reads a
    x = {"uv": np.float32([[0.5, 0.0], [2.0, 1.0], [-1.0, 3.0]])}
    np.testing.assert_allclose(evaluate_ir(fused, x), evaluate_ir(root, x), rtol=1e-6)
