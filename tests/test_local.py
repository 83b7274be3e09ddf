"""The local sampling rule (clbl/bandlimit/local.py): a subprogram averaged over k fixed points
of the footprint's full covariance, exact for quadratics, the subprogram itself at a zero
footprint; and the search's fallback to it from a result worse than one sample."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from clbl.bandlimit.local import SAMPLE_COUNTS, can_sample, pattern, sampled
from clbl.bandlimit.transform import bandlimit, sampled_shader
from clbl.ir.evaluate import evaluate_ir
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
    k = data["local_samples"]
    assert k in search_module.FALLBACK_SAMPLES and data["chosen"] == []
    assert data["search"]["fallback"]["reason"] == "is worse (forced)"
    assert data["search"]["fallback"]["samples"] == k
    for key in ("rmse", "rmse_heldout"):  # the sampled shader is better than one sample
        assert data[key]["bl"] < data[key]["1spp"]
    # the result directory reloads as the same sampled shader (clbl export)
    loaded = load_result(tmp_path)
    shader = loaded.shader
    assert loaded.root == sampled_shader(shader.root, k, "tent").root
    assert "local sampling rule" in (tmp_path / "index.html").read_text()
