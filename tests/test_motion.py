"""Motion: camera paths, the flicker measure, their evaluation and what a run with
scene.motion writes."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from clbl.metrics.temporal import flicker
from clbl.scene import Camera, scene_inputs
from clbl.scene.paths import PATHS, camera_path, path_views


@pytest.mark.parametrize("name", PATHS)
def test_a_path_moves_the_plane_under_the_camera_by_its_step(name):
    forward, sideways, yaw, seconds = PATHS[name]
    start = Camera(rotation_deg=10.0, offset=(0.3, -0.2))
    cams = camera_path(name, 4, start)
    assert len(cams) == 4 and cams[0] == start
    assert [c.time for c in cams] == pytest.approx([start.time + seconds * k for k in range(4)])
    x, y = np.array([30.5, 100.5]), np.array([200.5, 150.5])
    base = scene_inputs(cams[0], 256, 256, x, y)["position"][:, :2]
    for k, cam in enumerate(cams):
        assert cam.rotation_deg == pytest.approx(10.0 + yaw * k)
        # the ground point under a pixel is the same; its texture coordinate is that of the
        # point moved by k steps (forward along +y, sideways along +x) under the frame's yaw
        got = scene_inputs(cam, 256, 256, x, y)["uv"]
        r = math.radians(cam.rotation_deg)
        rot = cam.texture_scale * np.array([[math.cos(r), -math.sin(r)],
                                            [math.sin(r), math.cos(r)]])
        moved = base + np.array([sideways * k, forward * k])
        np.testing.assert_allclose(got, moved @ rot.T + np.asarray(start.offset), atol=1e-5)


def test_the_time_path_moves_a_time_driven_pattern_with_the_camera_still():
    from clbl.render import ShaderProgram
    from clbl.shader import from_source

    shader = from_source("void mainImage(out vec4 c, in vec2 p) { c = vec4(vec3("
                         "0.5 + 0.5 * sin(p.x / 8.0 + 4.0 * iTime)), 1.0); }", "waves.glsl")
    views = path_views("time", 3, 16, 16)
    assert len({dataclasses.replace(v.camera, time=0.0) for v in views}) == 1  # camera still
    frames = ShaderProgram(shader.root).render_1spp(views)
    assert np.abs(np.diff(frames, axis=0)).max() > 0.05  # the pattern moves


def test_paths_refuse_bad_input():
    with pytest.raises(ValueError, match="unknown camera path 'zoom'"):
        camera_path("zoom", 4)
    with pytest.raises(ValueError, match="at least 2 frames"):
        camera_path("dolly", 1)
    assert [v.name for v in path_views("pan", 3, 8, 8)] == ["pan/0", "pan/1", "pan/2"]


def test_flicker_measures_change_against_the_truths_change():
    rng = np.random.default_rng(0)
    truth = rng.random((5, 8, 8, 1))
    assert flicker(truth, truth) == 0.0
    # the true motion costs nothing: a constant offset of every frame moves exactly as the truth
    assert flicker(np.clip(truth * 0.5 + 0.25, 0, 1), truth * 0.5 + 0.25) == 0.0
    # a frozen image of a moving texture costs the whole motion
    frozen = np.repeat(truth[:1], 5, axis=0)
    assert flicker(frozen, truth) == pytest.approx(np.sqrt(np.mean(np.diff(truth, axis=0) ** 2)))
    # temporal noise of amplitude a on a static truth costs about a·√2
    static = np.full((40, 16, 16, 1), 0.5)
    noise = static + 0.05 * rng.standard_normal(static.shape)
    assert flicker(noise, static) == pytest.approx(0.05 * math.sqrt(2), rel=0.05)
    broken = truth.copy()
    broken[2, 0, 0] = np.nan
    assert np.isfinite(flicker(broken, truth)) and flicker(broken, truth) > 0
    with pytest.raises(ValueError, match="two frames"):
        flicker(truth[:1], truth[:1])
    with pytest.raises(ValueError, match="shape mismatch"):
        flicker(truth, truth[:3])


def test_band_limiting_flickers_less_than_one_sample():
    from clbl.bandlimit.transform import bandlimit
    from clbl.protocol import Protocol, evaluate_motion
    from clbl.render import ShaderProgram
    from clbl.shader import load

    shader = load("shaders/checker.glsl")
    bl = ShaderProgram(bandlimit(shader.root, "all", "tent").root)
    motion = evaluate_motion(shader, path_views("dolly", 5, 48, 48), Protocol(spp_truth=256),
                             {"bl": bl}, "dolly")
    f = motion.flicker
    assert set(f) == {"1spp", "16spp", "bl"}
    assert f["bl"] < f["16spp"] < f["1spp"]
    assert motion.metrics()["frames"] == 5


def test_a_run_with_motion_writes_flicker_previews_and_a_report(tmp_path):
    from PIL import Image

    from clbl.experiments.config import experiment_from_dict
    from clbl.experiments.run import run_experiment

    config = experiment_from_dict({
        "shader": "shaders/checker.glsl", "scene": {"size": 32, "motion": {
            "paths": ["dolly", "pan"], "frames": 4, "size": 32, "spp_truth": 64}},
        "protocol": {"spp_truth": 64}, "output": {"export_glsl": False}})
    data = run_experiment(config, tmp_path, show_progress=False)
    assert set(data["motion"]) == {"dolly", "pan"} and data["motion"]["pan"]["frames"] == 4
    assert set(data["flicker"]) == {"1spp", "16spp", "bl"}
    on_disk = json.loads((tmp_path / "metrics.json").read_text())
    assert on_disk["flicker"] == pytest.approx(data["flicker"])
    for name in ("dolly", "pan"):
        with Image.open(tmp_path / "motion" / f"{name}.png") as im:
            assert im.is_animated and im.n_frames == 4
    page = (tmp_path / "index.html").read_text()
    assert "In motion" in page and "motion/dolly.png" in page
    assert "At equal cost" in page and "error against cost, training views" in page


def test_motion_config_names_bad_paths():
    from clbl.experiments.config import ConfigError, experiment_from_dict

    with pytest.raises(ConfigError, match="zoom"):
        experiment_from_dict({"shader": "shaders/checker.glsl",
                              "scene": {"motion": {"paths": ["zoom"]}}})
    with pytest.raises(ConfigError, match="frames"):
        experiment_from_dict({"shader": "shaders/checker.glsl",
                              "scene": {"motion": {"frames": 1}}})
