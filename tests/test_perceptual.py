"""Perceptual metrics (clbl/metrics/perceptual.py): FLIP and SSIM beside RMSE, in the
evaluation's metrics, the images written and the reports."""

from __future__ import annotations

import re

import numpy as np
import pytest

from clbl.metrics import perceptual, rmse


def _texture(size=48, seed=0):
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size] / size
    base = 0.5 + 0.4 * np.sin(20 * x) * np.cos(13 * y)
    return np.clip(base + 0.05 * rng.standard_normal((size, size)), 0, 1)[..., None]


def test_identical_images_score_perfectly():
    a = _texture()
    assert perceptual.flip_map(a, a).max() == 0.0
    assert perceptual.ssim(a, a) == pytest.approx(1.0)


def test_more_error_scores_worse_on_both():
    a = _texture()
    rng = np.random.default_rng(1)
    noise = rng.standard_normal(a.shape)
    small, large = np.clip(a + 0.02 * noise, 0, 1), np.clip(a + 0.2 * noise, 0, 1)
    assert perceptual.flip_map(small, a).mean() < perceptual.flip_map(large, a).mean()
    assert perceptual.ssim(small, a) > perceptual.ssim(large, a)


def test_grey_is_compared_as_grey_rgb():
    a, b = _texture(seed=2), _texture(seed=3)
    rgb = lambda g: np.repeat(g, 3, axis=-1)  # noqa: E731
    np.testing.assert_allclose(perceptual.flip_map(a, b), perceptual.flip_map(rgb(a), rgb(b)))
    assert perceptual.ssim(a, b) == pytest.approx(perceptual.ssim(rgb(a), rgb(b)))


def test_a_non_finite_pixel_is_the_worst_error_not_a_nan():
    a = _texture()
    broken = a.copy()
    broken[10, 10] = np.nan
    worst = a.copy()
    worst[10, 10] = 0.0 if a[10, 10, 0] > 0.5 else 1.0
    np.testing.assert_allclose(perceptual.flip_map(broken, a), perceptual.flip_map(worst, a))
    assert np.isfinite(perceptual.ssim(broken, a))
    # out-of-range values are clamped, as RMSE clamps them
    assert perceptual.flip_map(a + 5.0, a).mean() == pytest.approx(
        perceptual.flip_map(np.ones_like(a), a).mean())


@pytest.fixture(scope="module")
def evaluation():
    from clbl.bandlimit.transform import bandlimit
    from clbl.protocol import Protocol, evaluate
    from clbl.render import ShaderProgram
    from clbl.scene import view_set
    from clbl.shader import load

    shader = load("shaders/checker.glsl")
    views = list(view_set("paper", 40, 40))[:2]
    bl = ShaderProgram(bandlimit(shader.root, "all", "tent").root)
    return evaluate(shader, views, Protocol(spp_truth=256), variants={"bl": bl})


def test_evaluation_reports_flip_and_ssim_per_method(evaluation):
    m = evaluation.metrics()
    assert set(m["flip"]) == set(m["rmse"]) == set(m["ssim"])
    for key in ("flip", "ssim"):
        assert all(len(v) == 2 for v in m[f"{key}_per_view"].values())
        assert m[key]["1spp"] == pytest.approx(np.mean(m[f"{key}_per_view"]["1spp"]))
    # supersampling a checker removes visible aliasing: both metrics agree with RMSE
    assert m["flip"]["16spp"] < m["flip"]["1spp"] and m["ssim"]["16spp"] > m["ssim"]["1spp"]
    assert m["rmse"]["16spp"] == pytest.approx(rmse(evaluation.images["16spp"],
                                                    evaluation.images["truth"]))
    assert m["perceptual_settings"]["flip"]["ppd"] == 67.0


def test_flip_heatmaps_are_written_and_the_report_links_its_images(evaluation, tmp_path):
    from clbl.io import read_image
    from clbl.report.html import write_report
    from clbl.report.outputs import write_images

    paths = write_images(evaluation, tmp_path)
    view = evaluation.views[0].name
    flip = paths[view]["bl_flip"]
    assert flip.exists() and read_image(flip).shape[:2] == (40, 40)
    page = write_report([evaluation], {evaluation.shader: paths}, tmp_path, "t").read_text()
    # renders are linked, not inlined; only small plots (the cost curve) are embedded
    inlined = re.findall(r'<img[^>]* src="data:[^"]*" alt="([^"]*)"', page)
    assert all("error against cost" in alt for alt in inlined)
    sources = [s for s in re.findall(r'<img[^>]* src="([^"]+)"', page) if not s.startswith("data:")]
    assert sources and all((tmp_path / s).is_file() for s in sources)
    assert any(s.endswith("bl_flip.png") for s in sources)
