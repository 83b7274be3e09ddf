"""The honesty check on the paper's suite: at the default quick search, every suite shader's
result is at least as close to the ground truth as the shader at one sample, on the training
and on the held-out views (the search falls back to the local sampling rule rather than return
a worse shader: docs/method.md §5, step 7)."""

from __future__ import annotations

from pathlib import Path

import pytest

from clbl.ga.presets import preset
from clbl.ga.search import run_search
from clbl.protocol import Protocol
from clbl.shader import load

SUITE = sorted(p.stem for p in (Path(__file__).parents[1] / "shaders").glob("*.glsl"))


@pytest.mark.slow
@pytest.mark.parametrize("name", SUITE)
def test_no_searched_result_is_worse_than_one_sample(name):
    shader = load(Path(__file__).parents[1] / "shaders" / f"{name}.glsl")
    result = run_search(shader, preset("quick"), seed=0, kernel="tent", show_progress=False,
                        protocol=Protocol(spp_truth=256), size=32)
    for label, ev in (("training", result.training), ("held-out", result.heldout)):
        assert ev.rmse["bl"] <= ev.rmse["1spp"], (
            f"{name} {label}: bl {ev.rmse['bl']:.4f} > 1 spp {ev.rmse['1spp']:.4f}; "
            f"fallback {result.stats.get('fallback')}")
    assert len(SUITE) == 11


def test_the_aim_reads_the_truth_error_through_the_fitting_references_noise():
    """_short estimates a result's error against the truth from its error against a noisy
    16-sample reference and the twin's: on synthetic images whose truth errors are known it
    says short exactly where the truth error passes AIM times the baseline's (up to the
    noise of the estimate)."""
    import numpy as np

    from clbl.ga.population import _row_errors
    from clbl.ga.search import AIM, _short

    rng = np.random.default_rng(0)
    truth = rng.random((2, 20000, 3)).astype(np.float32) * 0.6 + 0.2
    noise = 0.05
    reference = truth + rng.normal(0, noise, truth.shape).astype(np.float32)
    twin = truth + rng.normal(0, noise, truth.shape).astype(np.float32)
    bands = np.zeros((2, 20000), np.int64)
    target = float(_row_errors(twin[None], reference, bands)[0])
    for ratio in (0.5, 0.7, 0.75, 0.85, 0.9, 1.0, 1.3):
        result = truth + rng.normal(0, ratio * noise, truth.shape).astype(np.float32)
        error = float(_row_errors(result[None], reference, bands)[0])
        assert _short(error, target) == (ratio > AIM), ratio
