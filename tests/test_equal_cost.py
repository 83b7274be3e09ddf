"""The equal-cost comparison: every timed evaluation scores each band-limited method against the
supersampler that takes as many samples as the method costs one-sample shades, and draws the
supersampler's error against its cost (1, 2, 4, 8 and the baseline's samples)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from clbl.protocol import CURVE_SPP, EQUAL_COST_MAX_SPP, equal_cost_spp
from clbl.metrics import rmse


@pytest.mark.parametrize("cost, spp", [(0.7, 1), (1.0, 1), (1.2, 2), (6.0, 6), (6.01, 7),
                                       (1e4, EQUAL_COST_MAX_SPP), (math.inf, EQUAL_COST_MAX_SPP),
                                       (math.nan, EQUAL_COST_MAX_SPP)])
def test_the_equal_cost_sample_count_is_the_cost_rounded_up(cost, spp):
    assert equal_cost_spp(cost) == spp


@pytest.fixture(scope="module")
def evaluation():
    from clbl.bandlimit.transform import bandlimit
    from clbl.protocol import Protocol, evaluate
    from clbl.render import ShaderProgram
    from clbl.scene import view_set
    from clbl.shader import load

    shader = load("shaders/checker.glsl")
    views = list(view_set("paper", 40, 40))[:2]
    program = ShaderProgram(shader.root)
    bl = ShaderProgram(bandlimit(shader.root, "all", "tent").root)
    protocol = Protocol(spp_truth=256)
    return evaluate(shader, views, protocol, program=program, variants={"bl": bl}), program, protocol


def test_each_band_limited_method_meets_the_supersampler_of_its_own_cost(evaluation):
    from clbl.scene.sampling import BASELINES

    ev, program, protocol = evaluation
    m = ev.metrics()
    entry = m["equal_cost"]["bl"]
    assert entry["cost"] == pytest.approx(ev.times["bl"] / ev.times["1spp"])
    assert entry["spp"] == equal_cost_spp(entry["cost"])
    # the supersampler is the baseline's kind with the baseline's samples, re-rendered here
    launch, read = program.launch_ss(ev.views, entry["spp"], protocol.seeds["baseline"],
                                     protocol.settings, BASELINES[protocol.baseline_kind])
    assert entry["rmse_supersampled"] == pytest.approx(rmse(read(launch()), ev.images["truth"]),
                                                       rel=1e-6)
    assert entry["rmse"] == m["rmse"]["bl"] and entry["flip"] == pytest.approx(m["flip"]["bl"])
    assert entry["rmse_ratio"] == pytest.approx(entry["rmse"] / entry["rmse_supersampled"])
    assert entry["flip_ratio"] == pytest.approx(entry["flip"] / entry["flip_supersampled"])
    assert not entry["capped"]
    # the baselines are not compared with themselves
    assert set(m["equal_cost"]) == {"bl"}


def test_the_cost_curve_has_every_count_with_its_own_error(evaluation):
    ev, _, _ = evaluation
    points = ev.metrics()["supersampling"]["points"]
    counts = [p["spp"] for p in points]
    assert counts == sorted(counts)
    assert {1, *CURVE_SPP, ev.spp_baseline} <= set(counts)
    by = {p["spp"]: p for p in points}
    assert by[1]["rmse"] == ev.rmse["1spp"] and by[1]["cost"] == 1.0
    assert by[ev.spp_baseline]["rmse"] == ev.rmse[ev.baseline]
    assert all(p["cost"] > 0 for p in points)
    # more samples of a checker, less error (each count its own stratified set)
    assert by[1]["rmse"] > by[4]["rmse"] > by[ev.spp_baseline]["rmse"]


def test_the_equal_cost_image_is_shown_and_reported(evaluation, tmp_path):
    from clbl.report.html import write_report
    from clbl.report.outputs import write_images
    from clbl.protocol import baseline_name

    ev, _, _ = evaluation
    spp = ev.metrics()["equal_cost"]["bl"]["spp"]
    paths = write_images(ev, tmp_path)
    view = ev.views[0].name
    name = baseline_name(spp)
    assert paths[view][name].exists()
    np.testing.assert_allclose(ev.view_errors(name), ev.supersampled[spp].rmse_per_view)
    page = write_report([ev], {ev.shader: paths}, tmp_path, "t").read_text()
    assert "At equal cost" in page and "error against cost" in page
    assert f"<td>{spp}</td>" in page


def test_an_untimed_evaluation_has_no_equal_cost_entry():
    from clbl.protocol import Protocol, evaluate
    from clbl.scene import view_set
    from clbl.shader import load

    shader = load("shaders/checker.glsl")
    ev = evaluate(shader, list(view_set("paper", 16, 16))[:1], Protocol(spp_truth=64),
                  timing=False)
    m = ev.metrics()
    assert m["equal_cost"] == {} and m["supersampling"]["points"] == []


def test_the_suite_table_carries_the_equal_cost_columns():
    from clbl.report.suite import goals, rows

    entry = lambda ratio: {"bl": {"spp": 3, "rmse_ratio": ratio, "flip_ratio": 0.5}}  # noqa: E731
    r = {"name": "checker", "kernel": "tent", "seed": 0, "chosen": [0],
         "rmse": {"1spp": 0.5, "16spp": 0.05, "bl": 0.04},
         "rmse_heldout": {"16spp": 0.05, "bl": 0.04},
         "time_ratio": {"ss16_over_bl": 6.0}, "search": {"wall_s": 1.0},
         "equal_cost": entry(0.4), "equal_cost_heldout": entry(1.5)}
    (row,) = rows({"checker": r})
    assert row["equal_cost_spp"] == 3 and row["ratio_equal_cost"] == 0.4
    assert row["heldout_ratio_equal_cost"] == 1.5 and row["flip_ratio_equal_cost"] == 0.5
    assert "At equal cost: 1 of 1 at or below" in goals([row])


def test_a_supersampler_that_is_exact_leaves_the_ratio_undefined(capsys):
    """A disc that 5 spp resolves exactly has an RMSE of 0: the line says the ratio is
    undefined (it printed 'infx'), and metrics.json holds null for it (clbl.jsontext)."""
    from clbl.cli import _echo_equal_cost
    from clbl.jsontext import dumps

    entry = {"cost": 4.1, "spp": 5, "capped": False, "rmse": 0.0016, "rmse_supersampled": 0.0,
             "rmse_ratio": math.inf, "flip": 0.01, "flip_supersampled": 0.0,
             "flip_ratio": math.inf}
    _echo_equal_cost({"bl": entry})
    out = capsys.readouterr().out
    assert "(undefined, FLIP undefined)" in out and "inf" not in out
    assert '"rmse_ratio": null' in dumps(entry)


def test_a_reused_evaluation_renders_only_what_changed(evaluation, monkeypatch):
    """A search that replaces its result after evaluating it re-scores the replacement
    alone: the ground truth (2048 samples a pixel) and the other methods are not rendered
    again, and every figure of an unchanged method is what it was."""
    from clbl.bandlimit.transform import bandlimit
    from clbl.protocol import evaluate
    from clbl.render import ShaderProgram
    from clbl.scene import view_set
    from clbl.shader import load

    first, program, protocol = evaluation
    shader = load("shaders/checker.glsl")
    other = ShaderProgram(bandlimit(shader.root, "all", "box").root)
    truths = []
    launch_ss = ShaderProgram.launch_ss

    def counted(self, views, spp, *args, **kwargs):
        launch, read = launch_ss(self, views, spp, *args, **kwargs)
        if spp != protocol.spp_truth:
            return launch, read
        truths.append(spp)
        return launch, lambda event: (truths.append("read"), read(event))[1]

    monkeypatch.setattr(ShaderProgram, "launch_ss", counted)
    again = evaluate(shader, first.views, protocol, program=program, variants={"bl": other},
                     reuse=first, changed=frozenset({"bl"}))
    assert truths == [protocol.spp_truth]  # (its launch is made, never read)
    np.testing.assert_array_equal(again.images["truth"], first.images["truth"])
    for m in ("1spp", first.baseline):
        assert again.rmse[m] == first.rmse[m]
    assert again.rmse["bl"] != first.rmse["bl"]
    want = rmse(ShaderProgram(bandlimit(shader.root, "all", "box").root).render_1spp(
        first.views, protocol.bl_settings), first.images["truth"])
    assert math.isclose(again.rmse["bl"], want, rel_tol=1e-6)
    for views in (first.views[:1], list(view_set("paper", 24, 24))[:2]):  # (fewer, smaller)
        with pytest.raises(ValueError, match="views and protocol it was made on"):
            evaluate(shader, views, protocol, program=program, reuse=first)
