"""The horizon in band-limited renders: the plane's analytic coverage of the pixel filter and
the depth strata of the band next to the horizon (kernels/scene.cl, clbl_stratum), checked
against the 2048-spp ground truth, which samples the horizon like any other edge."""

from __future__ import annotations

import numpy as np
import pytest

from clbl.bandlimit.transform import bandlimit
from clbl.metrics import rmse
from clbl.protocol import Protocol, evaluate
from clbl.render import RenderSettings, ShaderProgram
from clbl.scene import SEEDS, camera_params, view_set
from clbl.shader import from_source, load

COVER = RenderSettings(coverage=True)


@pytest.fixture(scope="module")
def views():
    return list(view_set("paper", 128, 128))


def _horizon_rows(views) -> list[np.ndarray]:
    """Per view, the rows within 2 px of the horizon."""
    rows = []
    for v in views:
        yh = camera_params(v.camera, v.width, v.height)[24]
        centers = np.arange(v.height) + 0.5
        rows.append(np.nonzero(np.abs(centers - yh) < 2.0)[0])
    return rows


def test_coverage_of_a_constant_is_the_filtered_silhouette(views):
    # A constant shader's ground truth is exactly the plane's coverage of the pixel filter.
    program = ShaderProgram(from_source("float shade(vec2 uv) { return 1.0; }").root)
    truth = program.render_ss(views, 2048, SEEDS["ground_truth"])
    point = program.render_1spp(views)
    covered = program.render_1spp(views, COVER)
    assert rmse(point, truth) > 0.02  # the point sample's hard horizon
    assert rmse(covered, truth) < 3e-4  # the truth's own sampling noise is ~1e-4
    rows = _horizon_rows(views)
    for i, r in enumerate(rows):
        assert r.size >= 3
        assert np.abs(covered[i, r] - truth[i, r]).max() < 0.01
    # Away from the band the render is the plain one-sample render, bit for bit.
    for i, r in enumerate(rows):
        far = np.setdiff1d(np.arange(views[i].height), np.arange(r.min() - 2, r.max() + 3))
        np.testing.assert_array_equal(covered[i, far], point[i, far])


@pytest.mark.parametrize("lanes", [1, 4])
def test_coverage_is_the_same_on_any_lane_count(views, lanes):
    root = bandlimit(load("shaders/checker.glsl").root, "all", "tent").root
    ref = ShaderProgram(root, lanes=16).render_1spp(views, COVER)
    got = ShaderProgram(root, lanes=lanes).render_1spp(views, COVER)
    np.testing.assert_allclose(got, ref, atol=2e-6)


def test_a_scattered_subset_of_pixels_takes_the_same_coverage(views):
    """The population kernel shades pixels in any order, so a lane group mixes rows far from
    the horizon with rows in its band: each pixel is what the full render gives it."""
    root = bandlimit(load("shaders/checker.glsl").root, "all", "tent").root
    program = ShaderProgram(root)
    full = program.render_1spp(views, COVER)
    w, h = views[0].width, views[0].height
    rows = _horizon_rows(views)[0]
    band = (rows[:, None] * w + np.arange(w)).ravel()
    rng = np.random.default_rng(5)
    pixels = rng.permutation(np.concatenate([band[::3], rng.choice(w * h, 400, replace=False)]))
    launch, read = program.launch_population(views, np.zeros((1, 1), np.float32), pixels, COVER)
    got = read(launch())[0]  # (V, n, C)
    want = full.reshape(len(views), w * h, -1)[:, pixels]
    np.testing.assert_allclose(got, want, atol=2e-6)


def test_strata_fix_the_horizon_row_of_step(views):
    # step's edge runs to the vanishing point: along a column s keeps its sign up to the
    # horizon, but a footprint linearized there spans s = 0 and blurs it to grey. The
    # strata put most of the near-horizon mass at depths where the linearization holds.
    shader = load("shaders/step.glsl")
    bl = {"bl": ShaderProgram(bandlimit(shader.root, "all", "tent").root)}
    plain = evaluate(shader, views, Protocol(coverage=False), timing=False, variants=bl)
    strata = evaluate(shader, views, Protocol(coverage=True), timing=False, variants=bl)
    truth = strata.images["truth"]
    rows = _horizon_rows(views)

    def band_error(img):
        return max(np.sqrt(np.mean((img[i, r] - truth[i, r]) ** 2)) for i, r in enumerate(rows))

    assert band_error(strata.images["bl"]) < 0.5 * band_error(strata.images["16spp"])
    assert band_error(plain.images["bl"]) > 2 * band_error(strata.images["16spp"])
    assert strata.rmse["bl"] < strata.rmse["16spp"] < plain.rmse["bl"]


def test_the_point_sampled_baseline_never_gets_coverage(views):
    shader = load("shaders/checker.glsl")
    a = evaluate(shader, views, Protocol(coverage=True), timing=False)
    b = evaluate(shader, views, Protocol(coverage=False), timing=False)
    for k in ("1spp", "16spp", "truth"):
        np.testing.assert_array_equal(a.images[k], b.images[k])
