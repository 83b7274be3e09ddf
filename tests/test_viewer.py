"""The report's live viewer (clbl/export/viewer.py) in a real browser: headless Chromium with
SwiftShader's WebGL2.  The page must load without errors, compile both programs, and its canvases
must show what OpenCL renders for the same view: the band-limited half within 8-bit rounding
(RMSE <= 2e-3, every pixel within 3/255), the one-sample half the same except where a sample sits
on an edge of the pattern (at most 1% of pixels more than 0.1 off)."""

from __future__ import annotations

import dataclasses
import subprocess
import tempfile

import numpy as np
import pytest

from clbl.bandlimit.transform import bandlimit
from clbl.export.viewer import CANVAS_GAP, viewer_html
from clbl.protocol import Protocol
from clbl.render import ShaderProgram
from clbl.scene import Camera, View
from clbl.shader import load
from clbl.testing.tools import require_tool

SIZE = 96
FLAGS = ["--headless=new", "--no-sandbox", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--force-device-scale-factor=1", "--hide-scrollbars",
         "--virtual-time-budget=5000", "--enable-logging=stderr", "--v=0"]


def _chromium() -> str:
    return require_tool("chromium", "chromium", "the viewer test needs it")


def _run(url: str, *args: str) -> subprocess.CompletedProcess:
    # a profile of its own: browsers of parallel test workers must not share one
    with tempfile.TemporaryDirectory(prefix="clbl-chromium-") as profile:
        run = subprocess.run([_chromium(), *FLAGS, f"--user-data-dir={profile}", *args, url],
                             capture_output=True, text=True, timeout=180)
    if run.returncode < 0:  # seen: SIGTRAP at start under an address-space limit (ulimit -v)
        pytest.fail(f"chromium died of signal {-run.returncode} (an address-space limit such "
                    f"as ulimit -v kills it at start): {run.stderr[-500:]}")
    return run


def _console_errors(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if "CONSOLE" in line and "ERROR" in line]


def _page(tmp_path, name: str):
    root = load(f"shaders/{name}.glsl").root
    bl = bandlimit(root, "all", "tent").root
    page = tmp_path / "viewer.html"
    page.write_text(viewer_html(root, bl, name, width=SIZE, height=SIZE))
    return root, bl, page.as_uri()


def _rgb(image):
    image = np.clip(image, 0, 1)
    return np.repeat(image, 3, axis=-1) if image.shape[-1] == 1 else image


@pytest.mark.parametrize("name,hash_,camera", [
    ("checker", "", Camera()),
    ("circles1", "#height=1.4&pitch=32&rotation=21&offset=0.5,-0.3",
     Camera(height=1.4, pitch_deg=32.0, rotation_deg=21.0, offset=(0.5, -0.3))),
    ("wood", "", Camera()),
    ("noise1", "#rotation=40&scale=2", Camera(rotation_deg=40.0, texture_scale=2.0)),
    # the curved surfaces, chosen in the address (the page's surface menu sets the same field)
    ("brick", "#geometry=sphere&scale=10", Camera(geometry="sphere", texture_scale=10.0)),
    ("checker", "#geometry=hyperboloid&scale=10&pitch=10",
     Camera(geometry="hyperboloid", texture_scale=10.0, pitch_deg=10.0)),
])
def test_viewer_matches_the_opencl_render(tmp_path, name, hash_, camera):
    from PIL import Image

    root, bl, url = _page(tmp_path, name)
    shot = tmp_path / "shot.png"
    run = _run(url + hash_, f"--window-size={2 * SIZE + 40},{SIZE + 140}",
               f"--screenshot={shot}")
    assert run.returncode == 0 and shot.exists(), run.stderr[-2000:]
    assert not _console_errors(run.stderr), _console_errors(run.stderr)
    pixels = np.asarray(Image.open(shot).convert("RGB"), np.float64) / 255
    views, protocol = [View(camera, SIZE, SIZE, "v")], Protocol()
    original = _rgb(ShaderProgram(root).render_1spp(views, protocol.settings)[0])
    # the viewer leaves out the horizon coverage, as the exported fragment shaders do
    settings = dataclasses.replace(protocol.bl_settings, coverage=False)
    limited = _rgb(ShaderProgram(bl).render_1spp(views, settings)[0])
    left = pixels[:SIZE, :SIZE]
    right = pixels[:SIZE, SIZE + CANVAS_GAP: 2 * SIZE + CANVAS_GAP]
    off = np.abs(right - limited)
    assert np.sqrt(np.mean(off ** 2)) <= 2e-3 and off.max() <= 3 / 255, off.max()
    assert (np.abs(left - original).max(axis=-1) > 0.1).mean() <= 0.01


def test_viewer_loads_ready_and_reports_what_it_compiled(tmp_path):
    _, _, url = _page(tmp_path, "circles1")
    run = _run(url, "--dump-dom")
    assert run.returncode == 0, run.stderr[-2000:]
    assert "<title>ready: circles1</title>" in run.stdout
    assert '<span id="status">ready</span>' in run.stdout
    assert "rotation 0.0°" in run.stdout
    assert not _console_errors(run.stderr)


def test_viewer_shows_errors_instead_of_failing_silently(tmp_path):
    _, _, url = _page(tmp_path, "checker")
    run = _run(url + "#pitch=abc", "--dump-dom")
    assert "<title>error: checker</title>" in run.stdout
    assert "bad view setting" in run.stdout
    run = _run(url + "#geometry=torus", "--dump-dom")
    assert "<title>error: checker</title>" in run.stdout
    assert "unknown geometry in the address: torus" in run.stdout
    # out of the camera's range (clbl.scene.camera.CAMERA_LIMITS): it was drawn
    for bad in ("height=-1", "fov=0", "pitch=95"):
        run = _run(url + "#" + bad, "--dump-dom")
        assert "<title>error: checker</title>" in run.stdout, bad
        assert "bad view setting in the address: " + bad in run.stdout


def test_a_run_writes_a_viewer_that_loads_and_its_report_links_it(tmp_path):
    from clbl.experiments.config import experiment_from_dict
    from clbl.experiments.run import run_experiment

    config = experiment_from_dict({"shader": "shaders/pulse.glsl", "scene": {"size": 32},
                                   "protocol": {"spp_truth": 64}})
    run_experiment(config, tmp_path, show_progress=False)
    viewer = tmp_path / "viewer.html"
    assert "href='viewer.html'" in (tmp_path / "index.html").read_text()
    run = _run(viewer.as_uri(), "--dump-dom")
    assert "<title>ready: pulse: clbl</title>" in run.stdout, run.stdout[-1000:]
