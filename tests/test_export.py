"""Export: every form validates (GLSL with glslangValidator as 330 core and ES 300, linked;
HLSL through glslangValidator's HLSL front end to SPIR-V; WGSL with naga), renders headless to
match the OpenCL render of the same band-limited shader (GLSL in OpenGL, moderngl on Mesa via
EGL; WGSL, and the HLSL's SPIR-V, as wgpu compute shaders on Mesa's lavapipe), and errors in
the source are located like everywhere else.

glslangValidator, Mesa's EGL and lavapipe are required dependencies (the Makefile installs
glslang-tools and mesa-vulkan-drivers): these tests fail, never skip, when they are missing.
"""

from __future__ import annotations

import functools
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from clbl.bandlimit.transform import bandlimit
from clbl.cli import EXIT_SHADER, main
from clbl.export.forms import TARGETS, export_all
from clbl.export.gl import GLRenderer
from clbl.export.webgpu import ComputeRenderer, adapter_name
from clbl.export.validate import ExportError, check, check_all
from clbl.metrics import rmse
from clbl.render import RenderSettings, ShaderProgram
from clbl.scene import camera_params, pixel_centers, scene_inputs, view_set
from clbl.scene.views import with_scene
from clbl.io.outdir import MANIFEST
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.ir.mapper import walk
from clbl.shader import from_source, load

ROOT = Path(__file__).resolve().parent.parent
SHADERS = sorted(p.stem for p in (ROOT / "shaders").glob("*.glsl"))
# dFdx/dFdy on a 2x2 quad are one-sided differences of uv at pixel spacing: they
# differ from the analytic Jacobian by the second derivative of the perspective map
# (largest towards the horizon) and are constant across each quad.  Quads that straddle
# the horizon differentiate against the sky's placeholder uv and are left out (in an
# engine the same happens at any silhouette edge).  bench/export.py
# measured 0.0012-0.0059 RMSE against the OpenCL render at 256x256 (worst: pulse with
# the box kernel, whose sharp edges are most sensitive to the width); the bound leaves
# headroom for the coarser 128x128 views used here.
DERIVATIVE_BOUND = 0.015
HORIZON_ROWS = 3


def test_validator_is_installed():
    assert shutil.which("glslangValidator"), "install glslang-tools (make setup does)"


@functools.lru_cache(maxsize=None)
def _bandlimited(name: str, kernel: str = "tent"):
    shader = load(ROOT / "shaders" / f"{name}.glsl")
    return shader, bandlimit(shader.root, "all", kernel).root


@pytest.mark.parametrize("kernel", ["gauss", "box", "tent"])
@pytest.mark.parametrize("name", SHADERS)
def test_every_form_validates(name, kernel):
    shader, root = _bandlimited(name, kernel)
    checked = check_all(export_all(root, header=name, targets=tuple(TARGETS)))
    # GLSL: library and shadertoy twice (330, 300 es), two fragments; HLSL and WGSL: two each
    assert len(checked) == 10


def test_invalid_glsl_is_caught():
    with pytest.raises(ExportError, match="failed validation"):
        check("broken.glsl", "float f() { return 1; }", "300 es")  # int -> float in ES


@pytest.fixture(scope="module")
def gl():
    return GLRenderer()


@pytest.fixture(scope="module")
def views():
    return list(view_set("paper", 128, 128))


@pytest.mark.parametrize("name", SHADERS)
def test_gl_render_matches_opencl(gl, views, name):
    shader, root = _bandlimited(name)
    opencl = ShaderProgram(root).render_1spp(views)
    analytic = gl.render(root, views, "analytic")
    assert rmse(analytic, opencl) <= 1e-3
    # the horizon strata of band-limited renders, in GL as in OpenCL
    covered = ShaderProgram(root).render_1spp(views, RenderSettings(coverage=True))
    assert rmse(gl.render(root, views, "analytic", coverage=True), covered) <= 1e-3
    derived = gl.render(root, views, "derivatives")
    quads = _full_quads(views)  # a quad straddling the horizon differentiates the sky's uv
    assert rmse(derived[quads], opencl[quads]) <= DERIVATIVE_BOUND


def test_a_supersampled_fragment_shader_is_the_mean_of_its_offsets(gl, views):
    """fragment_source(offsets=...), what bench/gl_cost.py times as the 16-spp supersampler:
    one offset at the centre is the one-sample render, four are the mean of the four."""
    shader = load(ROOT / "shaders" / "checker.glsl")
    few = views[:2]
    one = gl.render(shader.root, few, "analytic")
    np.testing.assert_array_equal(gl.render(shader.root, few, "analytic", offsets=[(0.0, 0.0)]),
                                  one)
    grid = [(-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25), (0.25, 0.25)]
    each = [gl.render(shader.root, few, "analytic", offsets=[o]) for o in grid]
    np.testing.assert_allclose(gl.render(shader.root, few, "analytic", offsets=grid),
                               np.mean(each, axis=0), atol=1e-5)
    assert not np.array_equal(each[0], each[3])  # (the offsets move the samples)


def test_bench_gl_cost_times_the_exports(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "gl.json"
    run = subprocess.run([sys.executable, str(ROOT / "bench" / "gl_cost.py"), "--only", "step",
                          "--size", "32", "--frames", "1", "--rounds", "1", "--json", str(out)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    [row] = json.loads(out.read_text())["rows"]
    assert row["shader"] == "step" and row["bl_from"] == "replace-all"
    assert row["cost_16spp"] > 0 and row["cost_bl"] > 0 and "bl / 1 spp" in run.stdout


def test_webgpu_runs_on_this_machine():
    assert adapter_name()  # lavapipe here and on CI: WebGPUError names the package otherwise


@pytest.mark.parametrize("target", ["wgsl", "hlsl"])
@pytest.mark.parametrize("name", SHADERS)
def test_wgsl_and_hlsl_render_like_opencl(views, name, target):
    """The WGSL export, and the HLSL export compiled to SPIR-V, as compute shaders on the
    scene's inputs with the analytic footprint (clbl.export.webgpu): the OpenCL render within
    float32 rounding (measured 1e-8..2e-5, bench/export.py)."""
    shader, root = _bandlimited(name)
    opencl = ShaderProgram(root).render_1spp(views)
    assert rmse(ComputeRenderer(root, target).render(views), opencl) <= 1e-3


# a shader reading every geometric input, so the GL scene's normal, position and view
# direction on curved surfaces are checked too
LIT = """vec3 shade(vec2 uv, vec3 position, vec3 normal, vec3 light_dir, vec3 view_dir) {
    float stripes = step(0.5, fract(uv.x + 0.1 * position.z));
    float lit = max(dot(normal, light_dir), 0.0) + 0.2 * max(dot(normal, view_dir), 0.0);
    return vec3(stripes * lit, 0.5 + 0.5 * normal.y, 0.5 + 0.5 * view_dir.x);
}
"""


@pytest.mark.parametrize("geometry", ["sphere", "hyperboloid"])
@pytest.mark.parametrize("name", ["checker", "brick", "noise1", "lit"])
def test_gl_render_matches_opencl_on_curved_surfaces(gl, tmp_path, geometry, name):
    if name == "lit":
        (tmp_path / "lit.glsl").write_text(LIT)
        shader = load(tmp_path / "lit.glsl")
        root = bandlimit(shader.root, "all", "tent").root
    else:
        shader, root = _bandlimited(name)
    views = with_scene(view_set("paper", 96, 96)[:2] + view_set("heldout", 96, 96)[1:2],
                       geometry, 10.0)
    opencl = ShaderProgram(root).render_1spp(views, RenderSettings(coverage=True))
    assert rmse(gl.render(root, views, "analytic", coverage=True), opencl) <= 1e-3
    one = ShaderProgram(root).render_1spp(views)
    assert rmse(gl.render(root, views, "analytic"), one) <= 1e-3
    if name == "lit":  # every geometric input through the WGSL print too
        assert rmse(ComputeRenderer(root, "wgsl").render(views), one) <= 1e-3
    # the original, one sample: a discontinuity flips a pixel where GL's and OpenCL's uv differ
    # in the last bits, so the pixels agree but for the odd one at an edge
    close = np.abs(gl.render(shader.root, views) - ShaderProgram(shader.root).render_1spp(views))
    assert np.mean(close.max(axis=-1) <= 1e-3) >= 0.995


def _full_quads(views) -> np.ndarray:
    """(V, H, W) mask of the pixels whose 2x2 derivative quad lies wholly on the plane, at
    least HORIZON_ROWS below the horizon: there uv ~ 1/(y - y_horizon), and a difference over
    one pixel is no longer close to the derivative (the whole first rows differ for a shader
    like step, whose edge runs to the horizon)."""
    masks = []
    for view in views:
        x, y = pixel_centers(view.width, view.height)
        hit = scene_inputs(view.camera, view.width, view.height, x, y)["hit"]
        y_horizon = camera_params(view.camera, view.width, view.height)[24]
        hit = (hit & (y >= y_horizon + HORIZON_ROWS)).reshape(view.height, view.width)
        quad = hit.reshape(view.height // 2, 2, view.width // 2, 2).all(axis=(1, 3))
        masks.append(np.repeat(np.repeat(quad, 2, axis=0), 2, axis=1))
    return np.stack(masks)


def test_export_cli_from_shader_and_result(tmp_path):
    runner = CliRunner()
    out = tmp_path / "checker"
    result = runner.invoke(main, ["export", "shaders/checker.glsl", "-o", str(out)])
    assert result.exit_code == 0, result.output
    # (and the manifest of what it wrote, which the next export into it removes first)
    assert {p.name for p in out.iterdir()} - {MANIFEST} == {"shade_bl.glsl", "shade_bl.330.frag",
                                               "shade_bl.300es.frag", "shadertoy.glsl",
                                               "shade_bl.hlsl", "shade_bl.ps.hlsl",
                                               "shade_bl.wgsl", "shade_bl.frag.wgsl"}
    hlsl = tmp_path / "hlsl"
    result = runner.invoke(main, ["export", "shaders/perlin.glsl", "--target", "hlsl",
                                  "-o", str(hlsl)])
    assert result.exit_code == 0, result.output
    assert {p.name for p in hlsl.iterdir()} - {MANIFEST} == {"shade_bl.hlsl", "shade_bl.ps.hlsl"}
    assert "float4 clbl_ps(ClblPixelIn i) : SV_Target" in (hlsl / "shade_bl.ps.hlsl").read_text()
    result = runner.invoke(main, ["export", "shaders/perlin.glsl", "--target", "metal",
                                  "-o", str(tmp_path / "metal")])
    assert result.exit_code == 2 and "'metal' is not one of" in result.output
    library = (out / "shade_bl.glsl").read_text()
    # the checker is one piecewise subprogram, its exact blur inline: no primitive family used
    assert "clbl_bl_" not in library and "float shade_bl(vec2 uv, vec2 sigma" in library
    bl = tmp_path / "bl"
    assert runner.invoke(main, ["bandlimit", "shaders/pulse.glsl", "--kernel", "box",
                                "--size", "32x32", "-o", str(bl)]).exit_code == 0
    result = runner.invoke(main, ["export", str(bl), "-o", str(tmp_path / "pulse")])
    assert result.exit_code == 0, result.output
    assert "clbl_bl_" not in (tmp_path / "pulse" / "shade_bl.glsl").read_text()


def test_export_of_a_bad_shader_is_a_located_error(tmp_path):
    bad = tmp_path / "bad.glsl"
    bad.write_text("float shade(vec2 uv) {\n    while (uv.x > 0.0) {}\n    return 1.0;\n}\n")
    result = CliRunner().invoke(main, ["export", str(bad), "-o", str(tmp_path / "out")])
    assert result.exit_code == EXIT_SHADER
    assert f"{bad}:2:5: not supported: this while loop" in result.output
    assert not (tmp_path / "out").exists()  # nothing written


# the composition shaders, whose moments widths carry the most new IR (variances of squares,
# blends, piecewise second moments): the GLSL print validates and renders like OpenCL
MOMENTS_SHADERS = ["circles1", "circles2", "noise2", "wood"]


@pytest.mark.parametrize("name", MOMENTS_SHADERS)
def test_moments_widths_export_validates_and_renders_like_opencl(gl, views, name):
    shader = load(ROOT / "shaders" / f"{name}.glsl")
    root = bandlimit(shader.root, "all", "tent", "moments").root
    assert len(check_all(export_all(root, header=name))) == 6
    opencl = ShaderProgram(root).render_1spp(views)
    assert rmse(gl.render(root, views, "analytic"), opencl) <= 1e-3


INT_DIVISION = """float shade(vec2 uv) {
    int a = int(floor(uv.x * 4.0)) - 8;
    int b = int(floor(uv.y * 2.0)) - 4;
    int m = (-2147483647 - 1) / (b == 0 ? -1 : 1);
    return float(a / b) * 0.1 + float(a % b) * 0.01 + float(m) * 1e-10 + float(m % -1);
}"""


def test_integer_division_by_zero_means_the_same_in_every_target(gl, views):
    """x / 0 = 0, x % 0 = x, INT_MIN / -1 = INT_MIN and INT_MIN % -1 = 0 (clbl.ir.evaluate),
    guarded in the printed code: C leaves them undefined, and PoCL gave -1 for 3 / 0."""
    root = from_source(INT_DIVISION).root
    grid = np.mgrid[0:8, 0:8].reshape(2, -1).T.astype(np.float32) * 0.5 + 0.01  # b = 0 at y ≈ 2
    np.testing.assert_array_equal(ShaderProgram(root).evaluate({"uv": grid}),
                                  evaluate_ir(root, {"uv": grid}))
    opencl = ShaderProgram(root).render_1spp(views)
    assert rmse(gl.render(root, views, "analytic"), opencl) <= 1e-6
    for target in ("wgsl", "hlsl"):
        assert rmse(ComputeRenderer(root, target).render(views), opencl) <= 1e-6


ROTATED_STRIPES = "float shade(vec2 uv) { return step(0.5, fract(1.5 * (uv.s + uv.t))); }"


def test_the_footprint_covariance_exports_to_every_target(gl, views):
    """Gradient widths read the covariance's cross term Σ_st: the GL scene computes it
    analytically and every export from dFdx/dFdy of uv (Σ = σ_px² J Jᵀ), so each renders the
    rotated views as the OpenCL scene does; each export validates."""
    shader = from_source(ROTATED_STRIPES)
    root = bandlimit(shader.root, "all", "tent", "gradient").root
    assert any(isinstance(e, N.Input) and e.name == "sigma_st" for e in walk(root))
    opencl = ShaderProgram(root).render_1spp(views)
    assert rmse(gl.render(root, views, "analytic"), opencl) <= 1e-3
    quads = _full_quads(views)
    assert rmse(gl.render(root, views, "derivatives")[quads], opencl[quads]) <= DERIVATIVE_BOUND
    for target in ("wgsl", "hlsl"):
        assert rmse(ComputeRenderer(root, target).render(views), opencl) <= 1e-3
    files = export_all(root, "rotated stripes: by clbl", ("glsl", "hlsl", "wgsl"))
    assert len(check_all(files)) >= 3
    assert "float sigma_st = CLBL_SIGMA_PX * CLBL_SIGMA_PX" in files["shade_bl.330.frag"]


@pytest.mark.parametrize("script, words", [("kill -FPE $$", "crashed (SIGFPE)"),
                                           ("sleep 30", "did not finish in 1 s")])
def test_a_validator_that_crashes_or_hangs_is_a_clear_error(tmp_path, monkeypatch, script,
                                                             words):
    """glslang's HLSL front end died of SIGFPE on a constant INT_MIN / -1 and clbl printed an
    empty error; a validator that hangs held the export for ever."""
    from clbl.export import glslang, validate

    fake = tmp_path / "glslangValidator"
    fake.write_text(f"#!/bin/sh\n{script}\n")
    fake.chmod(0o755)
    monkeypatch.setattr(glslang, "validator", lambda: str(fake))
    monkeypatch.setattr(glslang, "VALIDATOR_TIMEOUT_S", 1)
    with pytest.raises(ExportError, match=words.replace("(", r"\(").replace(")", r"\)")):
        validate.check_hlsl("shade_bl.ps.hlsl", "float4 clbl_ps() : SV_Target { return 0; }")


def test_a_webgpu_worker_that_never_answers_is_stopped_with_a_message(monkeypatch):
    """The worker's answer was read with no time limit: a hung driver hung the export."""
    import subprocess
    import sys

    from clbl.export import webgpu

    monkeypatch.setattr(webgpu, "WORKER_TIMEOUT_S", 0.5)
    worker = webgpu._Worker()
    worker.close()
    worker.proc = subprocess.Popen(  # reads its request, then says nothing
        [sys.executable, "-c", "import sys, time; sys.stdin.buffer.read(1); time.sleep(60)"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    with pytest.raises(webgpu.WebGPUError, match="did not answer validate within 0.5 s"):
        worker.call("validate", "fn main() {}", "x.wgsl")
    assert worker.proc.wait(timeout=10) != 0  # killed
