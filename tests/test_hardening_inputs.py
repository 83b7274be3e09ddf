"""Bad input gets a clear error and loses nothing: the hardening cases, each checked where a
user meets it (the CLI, through click's CliRunner), plus the pieces behind them.

NaN/Inf pixels (the render completes and counts them), baselines other than 16 spp,
options a user can get wrong (seed, device, output folder, size, sigma, replace: each a
message, never a traceback),
constant integer division by zero, octal literals, oversized and non-UTF-8 shaders.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from clbl.cli import EXIT_INTERNAL, EXIT_SHADER, main
from clbl.ga.population import _row_errors
from clbl.ir import nodes as N
from clbl.source.errors import ShaderError
from clbl.source import MAX_SOURCE_BYTES
from clbl.protocol import Protocol, ProtocolError, baseline_spp
from clbl.report.suite import csv_text, goals, markdown, rows, write_suite_report
from clbl.shader import from_source

SMALL = ["--size", "16x16", "--truth-spp", "16"]
STEP = Path("shaders/step.glsl").resolve()


@pytest.fixture
def runner():
    return CliRunner()


def _shader(tmp_path, body: str, name: str = "s.glsl"):
    path = tmp_path / name
    path.write_text(f"float shade(vec2 uv) {{\n    return {body};\n}}\n")
    return path


def _no_traceback(result):
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    assert result.exit_code != EXIT_INTERNAL, result.output  # (a bug in clbl, said as one)


def _forbid_rendering(monkeypatch):
    """Fail the test if the command gets as far as rendering.  Modules that import
    ``evaluate`` by name are imported first and patched too: one first imported while the
    patch is on would keep the fake after it is undone (and fail every later search)."""
    import importlib

    import clbl.protocol

    def evaluate(*args, **kwargs):
        raise AssertionError("rendered before refusing a bad option")

    users = [importlib.import_module(n) for n in ("clbl.ga.search", "clbl.testing.metamorphic")]
    for module in (clbl.protocol, *users):
        monkeypatch.setattr(module, "evaluate", evaluate)
    monkeypatch.setattr(importlib.import_module("clbl.api"), "_evaluate", evaluate)


# ---------------------------------------------------------------- case 2: NaN and Inf pixels

@pytest.mark.parametrize("body, kind", [
    ("sqrt(-1.0)", "nan"),
    ("pow(-1.0, 0.5)", "nan"),
    ("mod(uv.x, 0.0)", "nan"),
    ("normalize(vec2(0.0)).x", "nan"),
    ("1.0 / (uv.x - uv.x)", "inf"),
    ("uv.x > 0.5 && uv.y > 0.99 ? sqrt(-1.0) : fract(uv.x)", "nan"),  # a few pixels only
])
def test_nonfinite_pixels_are_counted_and_reported(runner, tmp_path, body, kind):
    out = tmp_path / "out"
    result = runner.invoke(main, ["render", str(_shader(tmp_path, body)), *SMALL, "-o", str(out)])
    _no_traceback(result)
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    counts = metrics["nonfinite"]["1spp"]
    assert counts["pixels"] > 0 and counts[kind] == counts["pixels"]
    first = counts["first"]
    assert first["view"].startswith("paper/") and 0 <= first["x"] < 16 and 0 <= first["y"] < 16
    assert all(math.isfinite(v) and 0 <= v <= 1 for v in metrics["rmse"].values())
    warning = re.search(r"warning: 1spp: (\d+) pixel\(s\) not finite .*view (\S+) x=(\d+) "
                        r"y=(\d+)", result.stderr)
    assert warning, result.stderr
    assert int(warning.group(1)) == counts["pixels"] and warning.group(2) == first["view"]
    assert (out / "paper_0" / "1spp.exr").exists()


def test_finite_render_reports_no_nonfinite(runner, tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(main, ["render", "shaders/step.glsl", *SMALL, "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert json.loads((out / "metrics.json").read_text())["nonfinite"] == {}
    assert "warning" not in result.stderr


def test_search_penalizes_nonfinite_individuals():
    reference = np.array([[[0.5], [0.25], [np.nan]]], np.float32)  # (V, n, C); one NaN pixel
    images = np.array([
        [[[0.5], [0.25], [0.1]]],  # exact where the reference is finite
        [[[np.inf], [0.25], [0.1]]],  # Inf where the reference is finite: penalized
        [[[0.5], [np.nan], [0.1]]],  # NaN likewise
        [[[0.5], [0.25], [np.nan]]],  # NaN only where the reference is NaN too
    ], np.float32)
    errors = _row_errors(images, reference, np.zeros((1, 3), np.int32))  # one octave
    assert errors[0] == pytest.approx(math.sqrt(1 / 3))  # the NaN reference pixel costs 1
    assert np.isnan(errors[1]) and np.isnan(errors[2])
    assert errors[3] == pytest.approx(errors[0])


# ---------------------------------------------------------------- case 6: other baselines

def test_render_spp_1_is_refused_with_a_reason(runner, tmp_path, monkeypatch):
    _forbid_rendering(monkeypatch)
    result = runner.invoke(main, ["render", "shaders/step.glsl", "--spp", "1", *SMALL,
                                  "-o", str(tmp_path)])
    _no_traceback(result)
    assert result.exit_code == 2
    assert "at least 2 samples" in result.stderr


def test_protocol_refuses_one_sample_baseline():
    with pytest.raises(ProtocolError, match="spp_baseline"):
        Protocol(spp_baseline=1)


def test_render_with_a_4spp_baseline_names_it(runner, tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(main, ["render", "shaders/step.glsl", "--spp", "4", *SMALL,
                                  "-o", str(out)])
    assert result.exit_code == 0, result.output
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics["rmse"]) == {"1spp", "4spp", "4spp_random"}
    assert metrics["spp_baseline"] == 4
    assert {"ss4_over_1spp", "ss4_over_4spp_random"} <= set(metrics["time_ratio"])
    assert (out / "paper_0" / "4spp.png").exists()


def _result(name, base, spp=16):
    key, ratio = f"{spp}spp", f"ss{spp}_over_bl"
    return {"name": name, "kernel": "tent", "seed": 0, "chosen": [0],
            "rmse": {"1spp": 0.5, key: base, "bl": 0.1},
            "rmse_heldout": {key: base, "bl": 0.1}, "time_ratio": {ratio: 10.0},
            "search": {"wall_s": 1.0}}


def test_suite_report_reads_any_baseline(tmp_path):
    table = rows({"a": _result("checker", 0.2, spp=4)})
    assert table[0]["rmse_4spp"] == 0.2 and table[0]["ratio_ours"] == pytest.approx(0.5)
    assert table[0]["ratio_paper"] is None  # the paper's ratio is against 16 spp
    assert goals(table).startswith("1 of 1 at or below the 4-spp error")
    assert "| rmse_4spp |" in markdown(table) and "rmse_16spp" not in csv_text(table)
    mixed = rows({"a": _result("checker", 0.2, spp=4), "b": _result("checker", 0.05)})
    header = csv_text(mixed).splitlines()[0].split(",")
    assert header.index("rmse_4spp") + 1 == header.index("rmse_16spp")
    assert mixed[1]["ratio_paper"] == pytest.approx(0.58)  # the 16-spp job, Table 2's checker
    assert mixed[0]["ratio_paper"] is None
    assert "baseline (4, 16 spp)" in goals(mixed)
    assert write_suite_report({"a": _result("checker", 0.2, spp=4)}, tmp_path, "t").exists()
    assert baseline_spp(["1spp", "16spp", "bl"]) == 16


def test_sweep_with_a_4spp_baseline_writes_its_report(runner, tmp_path):
    config = tmp_path / "sweep.yaml"
    config.write_text(
        f"name: four\nbase:\n  shader: {STEP}\n"
        "  scene: {size: 16}\n  protocol: {spp_truth: 32, spp_baseline: 4}\n"
        "  output: {images: true, export_glsl: false, report: false}\n"
        "grid:\n  search.seed: [0]\n")
    out = tmp_path / "out"
    result = runner.invoke(main, ["sweep", str(config), "--workers", "1", "-o", str(out)])
    _no_traceback(result)
    assert result.exit_code == 0, result.output
    summary = (out / "summary.md").read_text()
    assert "rmse_4spp" in summary and "at or below the 4-spp error" in summary


# ---------------------------------------------------------------- case 8: options and outputs

@pytest.mark.parametrize("command, args, message", [
    ("search", ["--seed", "-5"], "--seed"),
    ("render", ["--sigma-px", "nan"], "not a finite number"),
    ("render", ["--sigma-px", "inf"], "--sigma-px"),
    ("render", ["--size", "100000x100000"], "TiB"),
    ("bandlimit", ["--replace", ""], "expected all, none or ids"),
    ("bandlimit", ["--replace", " , "], "expected all, none or ids"),
    ("bandlimit", ["--replace", "1,,2"], "expected all, none or ids"),
])
def test_bad_options_are_refused_before_work(runner, tmp_path, monkeypatch, command, args,
                                             message):
    _forbid_rendering(monkeypatch)
    result = runner.invoke(main, [command, "shaders/step.glsl", *args, "-o", str(tmp_path / "o")])
    _no_traceback(result)
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert not (tmp_path / "o").exists()


def test_size_refusal_states_need_and_limit(runner, tmp_path):
    result = runner.invoke(main, ["render", "shaders/step.glsl", "--size", "100000x100000",
                                  "-o", str(tmp_path)])
    assert re.search(r"would need about [\d.]+ TiB .* the limit is [\d.]+ GiB", result.stderr)


@pytest.mark.parametrize("spec", ["pocl:x", "pocl:", "pocl:-1"])
def test_malformed_device_spec_is_a_usage_error(runner, spec):
    result = runner.invoke(main, ["--device", spec, "check", "shaders/step.glsl"])
    _no_traceback(result)
    assert result.exit_code == 2
    assert "device index" in result.stderr


@pytest.mark.parametrize("command, extra", [
    ("render", SMALL), ("bandlimit", ["--size", "16x16"]), ("search", ["--size", "16"]),
    ("export", []),
])
@pytest.mark.parametrize("where", ["/proc/clbl-x", "file/sub"])
def test_unwritable_output_is_refused_before_work(runner, tmp_path, monkeypatch, command, extra,
                                                  where):
    _forbid_rendering(monkeypatch)
    (tmp_path / "file").write_text("a file, not a folder")
    out = where if where.startswith("/") else str(tmp_path / where)
    result = runner.invoke(main, [command, "shaders/step.glsl", *extra, "-o", out])
    _no_traceback(result)
    assert result.exit_code == 2, result.output
    assert f"{out}: cannot write there" in result.stderr


def test_demo_and_run_check_their_output_first(runner, tmp_path, monkeypatch):
    _forbid_rendering(monkeypatch)
    result = runner.invoke(main, ["demo", "--size", "16x16", "-o", "/proc/clbl-x"])
    _no_traceback(result)
    assert result.exit_code == 2 and "cannot write there" in result.stderr
    config = tmp_path / "exp.yaml"
    config.write_text(f"shader: {STEP}\n")
    result = runner.invoke(main, ["run", str(config), "-o", "/proc/clbl-x"])
    _no_traceback(result)
    assert result.exit_code == 2 and "cannot write there" in result.stderr


def test_non_utf8_config_is_a_config_error(runner, tmp_path):
    config = tmp_path / "bad.yaml"
    config.write_bytes(b"shader: x.glsl\n\xff\xfe: 1\n")
    result = runner.invoke(main, ["run", str(config)])
    _no_traceback(result)
    assert result.exit_code == 5
    assert str(config) in result.stderr


def test_constant_integer_division_by_zero_folds(runner, tmp_path):
    root = from_source("float shade(vec2 uv) { return float(1 / 0) + float(7 % 0) + uv.x; }").root
    assert root.args[0] == N.Const(7.0, "float")  # 1 / 0 -> 0, 7 % 0 -> 7
    result = runner.invoke(main, ["render", str(_shader(tmp_path, "float(1 / 0)")), *SMALL,
                                  "-o", str(tmp_path / "out")])
    _no_traceback(result)
    assert result.exit_code == 0, result.output


# ---------------------------------------------------------------- case 9: literals and files

def test_octal_literals_follow_glsl():
    assert from_source("float shade(vec2 uv) { return float(017); }").root == N.Const(15.0,
                                                                                      "float")
    assert from_source("float shade(vec2 uv) { return float(0); }").root == N.Const(0.0, "float")
    assert from_source("float shade(vec2 uv) { return float(0x1F); }").root.value == 31.0


def test_invalid_octal_literal_is_located(runner, tmp_path):
    result = runner.invoke(main, ["check", str(_shader(tmp_path, "float(08) * uv.x"))])
    _no_traceback(result)
    assert result.exit_code == EXIT_SHADER
    lines = result.stderr.splitlines()
    assert lines[0].endswith("s.glsl:2:18: syntax error: invalid octal literal 08: a leading 0 "
                             "makes an integer octal in GLSL (digits 0-7); write 8 for decimal")
    assert lines[1] == "    return float(08) * uv.x;" and lines[2] == " " * 17 + "^~"


def test_oversized_shader_is_refused_quickly(runner, tmp_path):
    path = tmp_path / "big.glsl"
    path.write_text("float shade(vec2 uv) { return uv.x; }\n" + "// padding\n" * 30000)
    assert path.stat().st_size > MAX_SOURCE_BYTES
    result = runner.invoke(main, ["check", str(path)])
    _no_traceback(result)
    assert result.exit_code == EXIT_SHADER
    assert result.stderr.strip() == (f"{path}: not supported: the shader is larger than 256 KiB "
                                     f"({path.stat().st_size / 1024:.0f} KiB), the most clbl "
                                     "reads")
    with pytest.raises(ShaderError, match="larger than 256 KiB"):
        from_source("x" * (MAX_SOURCE_BYTES + 1))


def test_invalid_utf8_is_located_by_line_and_column(runner, tmp_path):
    path = tmp_path / "u.glsl"
    path.write_bytes(b"float shade(vec2 uv) {\n    return uv.x; // caf\xe9\n}\n")
    result = runner.invoke(main, ["check", str(path)])
    _no_traceback(result)
    assert result.exit_code == EXIT_SHADER
    lines = result.stderr.splitlines()
    assert lines[0] == f"{path}:2:24: syntax error: invalid UTF-8 byte 0xe9: shaders are UTF-8 text"
    assert lines[2] == " " * 23 + "^"


def test_byte_order_mark_is_accepted():
    assert from_source("\ufefffloat shade(vec2 uv) { return uv.x; }").checked.output == "float"


def test_unreadable_shader_names_the_file(runner, tmp_path):
    result = runner.invoke(main, ["check", str(tmp_path / "missing.glsl")])
    _no_traceback(result)
    assert result.exit_code == EXIT_SHADER
    assert result.stderr.strip() == (f"{tmp_path / 'missing.glsl'}: error: cannot read shader: "
                                     "No such file or directory")


def test_a_shader_too_large_once_unrolled_is_refused_at_its_loop(runner, tmp_path):
    """A 4096-iteration loop of cross products unrolled to tens of thousands of IR nodes and
    ran for over ten minutes in the pipeline fuzz.  A long loop now stays a loop (one of 4096
    iterations is accepted, tests/test_kept_loops.py), but loops of 8 iterations unroll
    even then: four of them nested are a located error at the innermost."""
    path = tmp_path / "big.glsl"
    path.write_text("float shade(vec2 uv) {\n    vec3 v = vec3(uv, 1.0);\n"
                    "    for (int a = 0; a < 8; a++) for (int b = 0; b < 8; b++)\n"
                    "    for (int c = 0; c < 8; c++)\n"
                    "    for (int i = 0; i < 8; i++) { v += cross(v, v.zxy) * 0.001; }\n"
                    "    return v.x;\n}\n")
    result = runner.invoke(main, ["check", str(path)])
    _no_traceback(result)
    assert result.exit_code == EXIT_SHADER
    assert f"{path}:5:5: not supported: the shader is" in result.output
    assert "at most 20000" in result.output
    assert "this loop unrolls to 4096 iterations in all" in result.output
