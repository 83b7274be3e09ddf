"""Hardening: widths of mixed scalar/vector nodes (a vec2 constant plus a scalar, mix of vectors
by a scalar, step of a scalar against a vector, swizzled) crashed search, run, bandlimit,
export and demo with IndexError.  The canonical IR is scalar, and the dataflow width of a
swizzled scalar is every component's."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from clbl.bandlimit.widths import CHOICES as WIDTH_CHOICES
from clbl.bandlimit.transform import bandlimit, dataflow_coefficients, switchable
from clbl.bandlimit.widths import Dataflow
from clbl.cli import main
from clbl.ir.elaborate import elaborate
from clbl.ir.evaluate import evaluate_ir
from clbl.shader import from_source

MIXED = {
    "vec2 + scalar, swizzled": "float shade(vec2 uv){ return fract((vec2(1.0, 2.0) + uv.x).yx).x; }",
    "mix of vectors by a scalar": "float shade(vec2 uv){ vec2 m = mix(vec2(0.1, 0.2), "
                                  "vec2(0.9, 0.4), uv.x); return fract(m * 3.0).y; }",
    "step of a scalar and a vector": "float shade(vec2 uv){ vec2 s = step(uv.x, vec2(0.3, 0.6));"
                                     " return s.x + fract(s.y * uv.t); }",
    "loop of swizzles and swizzle assignment": (
        "vec3 shade(vec2 uv){ vec3 col = vec3(0.2); vec2 p = uv;"
        " for (int i = 0; i < 3; i++) { p = p.yx * 2.03 + vec2(1.7, -0.3);"
        " col.rg *= 0.5 + 0.5 * step(0.5, fract(p)); } return col; }"),
}


@pytest.mark.parametrize("name", MIXED)
def test_every_width_model_and_the_search_start(name):
    shader = from_source(MIXED[name])
    for widths in (*WIDTH_CHOICES, "linear"):
        bandlimit(shader.root, "all", "tent", widths)
    coefficients = dataflow_coefficients(shader.root, switchable(shader.root, "tent"))
    assert np.isfinite(coefficients).all()


def test_dataflow_width_of_a_swizzled_scalar_on_raw_ir():
    raw = elaborate(from_source(MIXED["vec2 + scalar, swizzled"]).checked)
    arg = raw.base.args[0] if hasattr(raw, "base") else raw
    w = Dataflow()(arg)
    got = evaluate_ir(w, {"uv": np.zeros((2, 2), np.float32),
                          "sigma": np.array([[0.1, 0.2], [0.3, 0.4]], np.float32)})
    assert np.asarray(got).shape[0] == 2


@pytest.mark.parametrize("command", ["bandlimit", "search", "export"])
def test_commands_on_mixed_shaders(tmp_path, command):
    src = tmp_path / "mixed.glsl"
    src.write_text(MIXED["loop of swizzles and swizzle assignment"])
    args = {"bandlimit": ["--size", "32x32"], "search": ["--size", "32"], "export": []}[command]
    result = CliRunner().invoke(main, [command, str(src), *args, "-o", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.output
    if command != "export":
        metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
        assert np.isfinite(metrics["rmse"]["bl"])
