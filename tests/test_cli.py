"""End-to-end CLI tests: check, render (metrics.json and images), errors, device choice."""

import json

import pytest
from click.testing import CliRunner

from clbl.cli import EXIT_DEVICE, EXIT_INTERNAL, EXIT_SHADER, main
from clbl.device import DeviceError, select_device


@pytest.fixture
def runner():
    return CliRunner()


def test_check_lists_candidates(runner):
    result = runner.invoke(main, ["check", "shaders/circles1.glsl"])
    assert result.exit_code == 0, result.output
    # the step, and ss² + tt² recognized as one subprogram (its fracts and squares inside it),
    # shown at the first source site it covers
    assert "2 candidate node(s)" in result.output
    lines = [l for l in result.output.splitlines() if l.strip()[:1].isdigit()]
    assert [l.split()[1] for l in lines] == ["step", "piecewise"]
    # positions derived from the source, so that editing the shader's comments cannot break this
    source = open("shaders/circles1.glsl").read().splitlines()
    step_line = next(i for i, l in enumerate(source, 1) if "return step(" in l)
    ss_line = next(i for i, l in enumerate(source, 1) if "float ss" in l)
    assert lines[0].split()[2] == f"{step_line}:{source[step_line - 1].index('step(') + 1}"
    assert lines[-1].split()[2] == f"{ss_line}:{source[ss_line - 1].index('fract') + 1}"
    assert "replaces 0, 1, 2, 3 at once" in lines[-1]


def test_check_reports_located_error(runner, tmp_path):
    bad = tmp_path / "bad.glsl"
    bad.write_text("float shade(vec2 uv) {\n    return foo(uv.x);\n}\n")
    result = runner.invoke(main, ["check", str(bad)])
    assert result.exit_code == EXIT_SHADER
    assert f"{bad}:2:12: name error: unknown function 'foo'" in result.output
    assert "^~~" in result.output
    assert "Traceback" not in result.output


def test_render_writes_images_and_metrics(runner, tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(main, ["render", "shaders/checker.glsl", "--spp", "16",
                                  "--size", "64x64", "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["shader"] == "shaders/checker.glsl"
    assert metrics["views"] == [f"paper/{i}" for i in range(5)]
    # the stratified baseline, and the paper's random kind beside it
    assert set(metrics["rmse"]) == {"1spp", "16spp", "16spp_random"}
    assert metrics["rmse"]["16spp"] < 0.5 * metrics["rmse"]["1spp"]
    assert metrics["rmse"]["16spp"] < metrics["rmse"]["16spp_random"]
    assert metrics["baseline"] == "stratified"
    for view in range(5):
        for method in ("truth", "1spp", "16spp"):
            for ext in ("exr", "png"):
                assert (out / f"paper_{view}" / f"{method}.{ext}").stat().st_size > 0
    assert metrics["time_ratio"]["ss16_over_1spp"] > 1


def test_render_heldout_views(runner, tmp_path):
    result = runner.invoke(main, ["render", "shaders/ridges.glsl", "--views", "heldout",
                                  "--size", "32x32", "--truth-spp", "256", "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert all(v.startswith("heldout/") for v in metrics["views"])


@pytest.mark.parametrize("args, message", [
    (["--views", "nope"], "nope"),
    (["--size", "12x"], "WxH"),
    (["--size", "x12"], "WxH"),
    (["--size", "0"], "positive"),
])
def test_render_bad_options(runner, tmp_path, args, message):
    result = runner.invoke(main, ["render", "shaders/ridges.glsl", *args, "-o", str(tmp_path)])
    assert result.exit_code == 2
    assert message in result.output


def test_a_size_of_one_number_is_a_square(runner, tmp_path):
    """--size 32 is 32x32 for render and bandlimit, as it is for search and the YAML."""
    from clbl.io.images import read_image

    result = runner.invoke(main, ["bandlimit", "shaders/step.glsl", "--size", "32",
                                  "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert read_image(tmp_path / "paper_0" / "bl.exr").shape[:2] == (32, 32)


def test_unknown_device_is_a_clear_error(runner, monkeypatch, tmp_path):
    with pytest.raises(DeviceError, match="no OpenCL platform matches"):
        select_device("no-such-platform")
    monkeypatch.setenv("CLBL_DEVICE", "no-such-platform")
    out = tmp_path / "unused"  # tests write under tmp_path, never into the working tree
    result = runner.invoke(main, ["--device", "no-such-platform", "render",
                                  "shaders/ridges.glsl", "-o", str(out)])
    assert result.exit_code == EXIT_DEVICE
    assert "available:" in result.output
    assert not (out / "metrics.json").exists()  # nothing rendered, nothing written


def test_default_device_is_system_pocl():
    device = select_device()
    assert "pocl" in device.platform.version.lower()


def test_bandlimit_writes_source_opencl_and_metrics(runner, tmp_path):
    out = tmp_path / "bl"
    result = runner.invoke(main, ["bandlimit", "shaders/pulse.glsl", "--replace", "all",
                                  "--kernel", "box", "--widths", "gradient", "--size", "64x64",
                                  "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics["rmse"]) == {"1spp", "16spp", "16spp_random", "bl"}
    assert metrics["rmse"]["bl"] < metrics["rmse"]["1spp"]
    assert {"ss16_over_bl", "bl_over_1spp", "ss16_over_1spp",
            "16x1spp_over_bl"} <= set(metrics["time_ratio"])
    ratios = metrics["time_ratio"]  # the cross-check is n one-sample shades over bl's time
    assert ratios["16x1spp_over_bl"] == pytest.approx(16 / ratios["bl_over_1spp"])
    assert metrics["replaced"] == [2]  # the pulse, one piecewise subprogram of its floors
    source = (out / "bandlimited.glsl").read_text()
    # the floors' exact blur replaced them, the pulse as written only where the footprint is 0
    # (transform.faithful: its widths at most TINY_W) or the blur overflows
    assert "vec2 sigma" in source and "1.0e-07" in source and "3.4028235e+38" in source
    assert "clbl_shade" in (out / "bandlimited.cl").read_text()
    assert (out / "paper_0" / "bl.png").stat().st_size > 0
    # bl against the supersampler of its own cost: in metrics.json, on the terminal, on disk
    same = metrics["equal_cost"]["bl"]
    assert f"equal cost: bl costs {same['cost']:.1f} one-sample shades; {same['spp']}-spp" in (
        result.output)
    assert (out / "paper_0" / f"{same['spp']}spp.png").exists()


HAND = """// discs antialiased by hand: an fwidth-sized smoothstep
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 p = fragCoord / iResolution.y * 6.0;
    float d = length(fract(p) - 0.5) - 0.3;
    float w = fwidth(d);
    fragColor = vec4(vec3(1.0 - smoothstep(-w, w, d)), 1.0);
}
"""


def test_a_hand_antialiased_shader_is_compared_with_clbls(runner, tmp_path):
    """check reads it (the footprint its derivatives read given); bandlimit band-limits it as
    16x supersampling draws it and scores the shader as written beside, in its report."""
    shader = tmp_path / "hand.glsl"
    shader.write_text(HAND)
    result = runner.invoke(main, ["check", str(shader)])
    assert result.exit_code == 0, result.output
    assert "note: the shader antialiases by hand" in result.output
    out = tmp_path / "bl"
    result = runner.invoke(main, ["bandlimit", str(shader), "--size", "48x48", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "antialiases by hand" in result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert {"1spp", "bl", "hand"} <= set(metrics["rmse"])
    # the hand antialiasing, scored against the supersampled truth of what it smooths, is
    # nearer to it than the shader without it at one sample
    assert metrics["rmse"]["hand"] < metrics["rmse"]["1spp"]
    assert "hand" in (out / "index.html").read_text()
    assert (out / "paper_0" / "hand.png").is_file()


def test_the_search_scores_a_hand_antialiased_shader_as_written_beside_its_result(runner,
                                                                                    tmp_path):
    shader = tmp_path / "hand.glsl"
    shader.write_text(HAND)
    out = tmp_path / "search"
    result = runner.invoke(main, ["search", str(shader), "--size", "32", "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["hand_antialiased"] is True
    assert {"hand", "bl", "1spp"} <= set(metrics["rmse"]) and "hand" in metrics["rmse_heldout"]
    # both against the supersampler of their own cost, on both view sets
    assert {"hand", "bl"} <= set(metrics["equal_cost"]) and "bl" in metrics["equal_cost_heldout"]
    assert "equal cost (held-out): bl costs" in result.output
    report = (out / "index.html")
    assert not report.exists() or "At equal cost" in report.read_text()


def test_hand_removed_narrows_the_derivatives_to_a_quarter_pixel():
    import numpy as np

    from clbl.ir.evaluate import evaluate_ir
    from clbl.shader import from_source

    hand = from_source("float shade(vec2 uv) {\n    return fwidth(uv.x * 3.0);\n}\n", "w.glsl")
    assert hand.hand_antialiased
    removed = hand.hand_removed()
    assert not from_source("float shade(vec2 uv) {\n    return uv.x;\n}\n").hand_antialiased
    inputs = {"uv": np.zeros((4, 2), np.float32), "sigma": np.full((4, 2), 0.01, np.float32)}
    full, quarter = (evaluate_ir(s.root, inputs) for s in (hand, removed))
    np.testing.assert_allclose(full, 3.0 * 0.01 / 0.5, rtol=1e-6)  # σ / σ_px a pixel
    np.testing.assert_allclose(quarter, full / 4, rtol=1e-6)


def test_bandlimit_rejects_unknown_node_ids(runner, tmp_path):
    result = runner.invoke(main, ["bandlimit", "shaders/pulse.glsl", "--replace", "0,9",
                                  "-o", str(tmp_path)])
    assert result.exit_code == 2
    assert "no candidate node(s) [9]" in result.output


def _tiny_experiment(tmp_path, name="pulse"):
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"shader: {ROOT}/shaders/{name}.glsl\nscene:\n  size: 32\n"
                    "protocol:\n  spp_truth: 256\nsearch:\n  preset: quick\n  kernel: box\n")
    return path


ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent


def test_run_experiment_writes_report_metrics_and_glsl(runner, tmp_path):
    out = tmp_path / "run"
    result = runner.invoke(main, ["run", str(_tiny_experiment(tmp_path)), "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert {"1spp", "16spp", "replace_all", "searched", "bl", "bl_gl"} <= set(metrics["rmse"])
    assert metrics["gl_vs_opencl_rmse"] < 1e-3
    assert "bl" in metrics["rmse_heldout"] and metrics["chosen"]
    assert (out / "index.html").stat().st_size > 0
    assert (out / "glsl" / "shade_bl.300es.frag").exists()
    assert (out / "log.jsonl").read_text().strip()


def test_run_reports_config_errors_with_key_and_line(runner, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"shader: {ROOT}/shaders/pulse.glsl\nsearch:\n  kernel: gausian\n")
    result = runner.invoke(main, ["run", str(bad), "-o", str(tmp_path / "o")])
    assert result.exit_code == 5
    assert f"{bad}:3: search.kernel" in result.output and "gauss, box, tent" in result.output


def test_sweep_runs_and_resumes(runner, tmp_path):
    a, b = _tiny_experiment(tmp_path, "pulse"), _tiny_experiment(tmp_path, "ridges")
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"name: tiny\nexperiments: [{a}, {b}]\nworkers: 1\n")
    out = tmp_path / "sweep"
    result = runner.invoke(main, ["sweep", str(sweep), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "2 done" in result.output
    table = (out / "summary.csv").read_text()
    assert "pulse" in table and "ridges" in table and "0.24" in table  # the paper's pulse ratio
    again = runner.invoke(main, ["sweep", str(sweep), "-o", str(out)])
    assert "2 already finished" in again.output


def test_check_says_where_the_shader_itself_computes_nan(runner, tmp_path):
    """A shader that is NaN on most of the plane (sqrt of a negative): clbl check names the
    share of pixels and the first node that made it, with its source line; a finite shader
    gets no note."""
    bad = tmp_path / "nan.glsl"
    bad.write_text("float shade(vec2 uv) {\n    float r = uv.x * 0.5;\n"
                   "    return sqrt(r - 1.0) + 0.5;\n}\n")
    result = runner.invoke(main, ["check", str(bad)])
    assert result.exit_code == 0, result.output
    assert "computes NaN or infinity on" in result.output
    assert f"the first from sqrt at {bad}:3:12" in result.output
    good = tmp_path / "ok.glsl"
    good.write_text("float shade(vec2 uv) {\n    return fract(uv.x);\n}\n")
    assert "NaN" not in runner.invoke(main, ["check", str(good)]).output


def test_a_bug_in_clbl_is_said_as_one_with_its_traceback_kept(runner, tmp_path, monkeypatch):
    """No traceback on the terminal even for clbl's own failures: one line saying it is a bug
    in clbl, exit status 70, and the traceback written beside the command's results."""
    import clbl.api

    def broken(*args, **kwargs):
        raise KeyError("bits")

    monkeypatch.setattr(clbl.api, "load", broken)  # (render's)
    shader = tmp_path / "s.glsl"
    shader.write_text("float shade(vec2 uv) { return fract(uv.x); }\n")
    out = tmp_path / "out"
    out.mkdir()
    result = runner.invoke(main, ["render", str(shader), "--size", "16", "-o", str(out)])
    assert result.exit_code == EXIT_INTERNAL and "Traceback" not in result.output
    assert "internal error: clbl render failed (KeyError: 'bits')" in result.output
    assert "This is a bug in clbl" in result.output
    assert "KeyError" in (out / "traceback.txt").read_text()
