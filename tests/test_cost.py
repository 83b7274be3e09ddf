"""The search's cost model (clbl/bandlimit/cost.py): the measured table covers every primitive
and the costs it gives order shaders as their device time does."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from clbl.bandlimit import cost as C
from clbl.bandlimit.noise import NOISE_PRIMITIVES
from clbl.bandlimit.primitives import PRIMITIVES
from clbl.bandlimit.transform import bandlimit
from clbl.ir import nodes as N
from clbl.shader import from_source

ROOT = Path(__file__).resolve().parents[1]
STEP = "float shade(vec2 uv) { return step(0.5, fract(uv.s * 8.0)); }"


def test_table_covers_every_primitive_and_its_builtin():
    table = C.table()
    for name in [*PRIMITIVES, *NOISE_PRIMITIVES]:
        entry = f"bl/{name}"
        assert table[entry] > 0, entry
        assert C.plain_counterpart(entry) in table, entry
    assert table["plain/mad"] == 1.0 and "plain/loop" not in table


def test_costs_order_kernels_and_replacements():
    root = from_source(STEP).root
    plain = C.shader_cost(root)
    tent = C.shader_cost(bandlimit(root, "all", "tent").root)
    gauss = C.shader_cost(bandlimit(root, "all", "gauss").root)
    assert plain < tent < gauss  # the Gaussian's erfc and exp cost more than the tent's ramps
    # each distinct node once: a shared subexpression is not paid twice
    shared = from_source("float shade(vec2 uv) { float a = sin(uv.s); return a * a + a; }").root
    once = from_source("float shade(vec2 uv) { return sin(uv.s); }").root
    assert C.shader_cost(shared) - C.shader_cost(once) == 2.0  # one mul, one add


def test_vector_nodes_cost_per_component():
    uv = N.Input("uv", "vec2")
    one = C.node_cost(N.Call("sin", (N.Swizzle(uv, (0,), "float"),), "float"))
    assert C.node_cost(N.Call("sin", (uv,), "vec2")) == 2 * one == 2 * C.table()["plain/sin"]
    assert C.node_cost(uv) == 0.0


def test_bench_writes_the_table_it_is_read_from(tmp_path, monkeypatch):
    """bench/primitives.py on a few argument values: it times every entry and its JSON has the
    table's keys (the package table itself is left alone: --no-write-table)."""
    out = tmp_path / "p.json"
    run = subprocess.run([sys.executable, str(ROOT / "bench" / "primitives.py"), "--rounds", "1",
                          "--calls", "4", "--items", "16384", "--no-write-table",
                          "--json", str(out)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    record = json.loads(out.read_text())
    assert set(C.table()) <= set(record["cost_mad"])
    assert "bl/step0_gauss" in run.stdout
