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
