"""Noise builtin throughput: Gabor noise on whole lanes against the former lane-serial code.

    python bench/noise.py [--n 32768] [--lanes 1,16] [--rounds 3] [--gt-size 128]
                          [--gt-spp 16] [--json PATH]

``clbl_gabor`` and ``clbl_bl_gabor`` (clbl/kernels/noise.cl) compute on lanef/lanei/uintN
vectors; before that rewrite they looped over the CLBL_LANES elements and called
scalar code per element, which PoCL does not vectorize; that code is reconstructed here
(:data:`SERIAL_SOURCE`, names ``clbl_serial_*``) so both run in the same program and the same
run, and are compared as ratios.

* **builtins** -- Mcalls/s (one call = one point, so a lanef call counts CLBL_LANES) of a
  kernel that only loads the arguments, calls the builtin and stores the result, on ``--n``
  random points in [-40, 40]^2 with per-point frequency in [0.5, 4] and orientation in
  [0, pi], for each lane count of ``--lanes``: ``gabor``; ``bl_gabor`` with footprint 0.05
  (every lane visits the 3x3 cells), 0.5 (7x7) and "mixed" (log-uniform in [1e-3, 1.5] per
  point and axis, independently: lanes of one vector reach from 1 to 6 cells, the vector code
  visits the lanes' maximum and masks -- its worst case); ``pnoise`` (the device library's,
  table lookups as per-lane gathers) for comparison.  ``max |diff|`` is vector against serial output.
  Timed from OpenCL profiling events (:func:`clbl.metrics.timing.time_kernel`, median of 5
  after a warm-up), ``--rounds`` interleaved rounds, the fastest kept (as bench/render.py).
* **ground truth** -- a shader with 3 gabor calls rendered by the ``clbl_render_ss`` kernel
  (the one the 2048-spp ground truth uses, lanes = samples of one pixel) on the five paper
  views at ``--gt-size``^2, ``--gt-spp`` samples (a multiple of 16 so every lane is used),
  vector vs serial (median of 3, fastest of ``--rounds`` interleaved rounds); its time is
  linear in pixels and samples, so the estimate for the protocol's 2048 spp at 256x256 x 5
  views is t * (256^2 / gt-size^2) * (2048 / gt-spp).  ``from calls/s`` is the same estimate
  from the 16-lane gabor rate alone (3 * 256^2 * 5 * 2048 calls at the builtin table's rate),
  a cross-check that ignores the scene and sampling (and the builtin table's per-point
  frequency and orientation).

Prints the tables and writes JSON (default ``out/bench/noise.json``).  Times are device times
on the selected OpenCL device (PoCL by default, ``CLBL_DEVICE`` to change).
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import sys
from pathlib import Path
from unittest import mock

import numpy as np
import pyopencl as cl

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import clbl.render  # noqa: E402
from clbl.codegen.opencl import (  # noqa: E402
    DEFAULT_LANES, lane_header, noise_source, program_source,
)
from clbl.device import get_device  # noqa: E402
from clbl.metrics.timing import fastest_round  # noqa: E402
from clbl.protocol import Protocol  # noqa: E402
from clbl.render import GROUP, ShaderProgram  # noqa: E402
from clbl.scene import SEEDS, view_set  # noqa: E402
from clbl.shader import from_source  # noqa: E402

from _table import (  # noqa: E402  (bench/, beside this script)
    add_lane_arguments, lane_counts as parse_lane_counts, table, write_json,
)


def serial_hashes() -> str:
    """noise.cl's cell hash, LCG and unit float on one value instead of a lane: the lane
    code with scalar types (one place for the hash constants)."""
    source = noise_source()
    lane = source[source.index("laneu clbl_cell_hash("):source.index("lanef clbl_gabor_norm(")]
    for old, new in (("laneu", "uint"), ("lanei", "int"), ("lanef", "float"),
                     ("convert_float_u(", "convert_float(")):  # as_laneu is as_uint now
        lane = lane.replace(old, new)
    return re.sub(r"\bclbl_", "clbl_serial_", lane)


# The lane-serial Gabor builtins as they were before the vector rewrite (commit f344b61),
# renamed; they use noise.cl's constants.
SERIAL_SOURCE = serial_hashes() + r"""
int clbl_serial_lattice(float f)
{
    f = isnan(f) ? 0.0f : clamp(f, -1073741824.0f, 1073741824.0f);
    return (int)f;
}
float clbl_serial_norm(float f)
{
    float e = exp(-CLBL_TWO_PI * f * f / CLBL_A2);
    return 1.0f / sqrt((float)CLBL_GABOR_IMPULSES * (1.0f + e) / (4.0f * CLBL_A2));
}
float clbl_serial_sum(float x, float y, float ks, float kt, float es, float et, int rs, int rt)
{
    float cx = floor(x), cy = floor(y);
    float fx = x - cx, fy = y - cy;
    int ix = clbl_serial_lattice(cx), iy = clbl_serial_lattice(cy);
    float acc = 0.0f;
    for (int dj = -rt; dj <= rt; ++dj)
        for (int di = -rs; di <= rs; ++di) {
            uint s = clbl_serial_cell_hash(ix + di, iy + dj);
            for (int n = 0; n < CLBL_GABOR_IMPULSES; ++n) {
                s = clbl_serial_lcg(s);
                float ux = clbl_serial_unit(s);
                s = clbl_serial_lcg(s);
                float uy = clbl_serial_unit(s);
                s = clbl_serial_lcg(s);
                float wt = (s >> 31) != 0u ? 1.0f : -1.0f;
                float dx = fx - ((float)di + ux), dy = fy - ((float)dj + uy);
                float env = exp(-(es * (dx * dx) + et * (dy * dy)));
                acc = acc + wt * env * cos(ks * dx + kt * dy);
            }
        }
    return acc;
}
float clbl_serial_gabor1(float x, float y, float f, float om)
{
    float k = CLBL_TWO_PI * f;
    float acc = clbl_serial_sum(x, y, k * cos(om), k * sin(om), CLBL_PI_A2, CLBL_PI_A2, 1, 1);
    return acc * clbl_serial_norm(f);
}
float clbl_serial_bl_gabor1(float x, float y, float ws, float wt, float f, float om)
{
    float vs = CLBL_S0_SQ + ws * ws, vt = CLBL_S0_SQ + wt * wt;
    float k = CLBL_TWO_PI * f;
    float ks = k * cos(om), kt = k * sin(om);
    float amp = CLBL_S0_SQ / sqrt(vs * vt) *
                exp(-0.5f * CLBL_S0_SQ * (ks * ks * (ws * ws) / vs + kt * kt * (wt * wt) / vt));
    int rs = min((int)ceil(4.0f * sqrt(vs)), CLBL_GABOR_MAX_CELLS);
    int rt = min((int)ceil(4.0f * sqrt(vt)), CLBL_GABOR_MAX_CELLS);
    float acc = clbl_serial_sum(x, y, ks * CLBL_S0_SQ / vs, kt * CLBL_S0_SQ / vt,
                                0.5f / vs, 0.5f / vt, rs, rt);
    return acc * amp * clbl_serial_norm(f);
}
#define CLBL_SERIAL_PTR(v) ((const float *)&(v))
lanef clbl_serial_gabor(lanef x, lanef y, lanef f, lanef om)
{
    lanef out;
    float *o = (float *)&out;
    for (int l = 0; l < CLBL_LANES; ++l)
        o[l] = clbl_serial_gabor1(CLBL_SERIAL_PTR(x)[l], CLBL_SERIAL_PTR(y)[l],
                                  CLBL_SERIAL_PTR(f)[l], CLBL_SERIAL_PTR(om)[l]);
    return out;
}
lanef clbl_serial_bl_gabor(lanef x, lanef y, lanef ws, lanef wt, lanef f, lanef om)
{
    lanef out;
    float *o = (float *)&out;
    for (int l = 0; l < CLBL_LANES; ++l)
        o[l] = clbl_serial_bl_gabor1(CLBL_SERIAL_PTR(x)[l], CLBL_SERIAL_PTR(y)[l],
                                     CLBL_SERIAL_PTR(ws)[l], CLBL_SERIAL_PTR(wt)[l],
                                     CLBL_SERIAL_PTR(f)[l], CLBL_SERIAL_PTR(om)[l]);
    return out;
}
"""

BENCH_KERNELS = r"""
#define CLBL_BENCH(name, expr)                                                              \
    __kernel void name(__global const float *px, __global const float *py,                 \
                       __global const float *pws, __global const float *pwt,               \
                       __global const float *pf, __global const float *pom,                \
                       __global float *out)                                                \
    {                                                                                       \
        int g = get_global_id(0);                                                           \
        lanef x = CLBL_VLOAD(g, px), y = CLBL_VLOAD(g, py), ws = CLBL_VLOAD(g, pws);        \
        lanef wt = CLBL_VLOAD(g, pwt), f = CLBL_VLOAD(g, pf), om = CLBL_VLOAD(g, pom);      \
        CLBL_VSTORE(expr, g, out);                                                          \
    }
CLBL_BENCH(bench_gabor, clbl_gabor(x, y, f, om))
CLBL_BENCH(bench_gabor_serial, clbl_serial_gabor(x, y, f, om))
CLBL_BENCH(bench_bl_gabor, clbl_bl_gabor(x, y, ws, wt, f, om))
CLBL_BENCH(bench_bl_gabor_serial, clbl_serial_bl_gabor(x, y, ws, wt, f, om))
CLBL_BENCH(bench_pnoise, clbl_pnoise(x, y))
"""

# (builtin, case, kernel of the vector code, kernel of the serial code or None, footprint)
CASES = [
    ("gabor", "-", "bench_gabor", "bench_gabor_serial", None),
    ("bl_gabor", "w=0.05 (3x3)", "bench_bl_gabor", "bench_bl_gabor_serial", 0.05),
    ("bl_gabor", "w=0.5 (7x7)", "bench_bl_gabor", "bench_bl_gabor_serial", 0.5),
    ("bl_gabor", "w mixed", "bench_bl_gabor", "bench_bl_gabor_serial", "mixed"),
    ("pnoise", "-", "bench_pnoise", None, None),
]

GT_SHADER = """float shade(vec2 uv) {
    float n = gabor(uv * 2.0, 1.0, 0.5) + 0.6 * gabor(uv * 3.0, 1.5, 2.0)
            + 0.4 * gabor(uv * 5.0, 2.0, 1.2);
    return saturate(0.5 + 0.25 * n);
}"""
GT_CALLS = 3


def bench_source(lanes: int) -> str:
    from clbl.codegen.opencl import library_program

    # pnoise comes from the device library (clbl/library/noise.py), Gabor from noise.cl
    return "\n".join([lane_header(lanes, 1), library_program(["clbl_pnoise"]), noise_source(),
                      SERIAL_SOURCE, BENCH_KERNELS])


def serial_program_source(root, lanes: int = DEFAULT_LANES) -> str:
    """program_source with the generated shader calling the lane-serial Gabor builtins."""
    source = program_source(root, lanes)
    marker = "/* ---- generated shader ---- */"
    head, tail = source.split(marker)
    tail = re.sub(r"\bclbl_(bl_)?gabor\(", r"clbl_serial_\1gabor(", tail)
    return head + SERIAL_SOURCE + marker + tail


def builtin_inputs(n: int, footprint, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-40, 40, (2, n)).astype(np.float32)
    if footprint == "mixed":
        ws, wt = np.exp(rng.uniform(np.log(1e-3), np.log(1.5), (2, n))).astype(np.float32)
    else:
        ws = wt = np.full(n, 0.0 if footprint is None else footprint, np.float32)
    f = rng.uniform(0.5, 4.0, n).astype(np.float32)
    om = rng.uniform(0.0, np.pi, n).astype(np.float32)
    return [x, y, ws, wt, f, om]


def builtin_rates(device, n: int, lane_counts, rounds: int) -> dict:
    """Mcalls/s per (lanes, case, code), fastest of ``rounds`` interleaved rounds."""
    ctx, queue = device.context, device.queue
    ro = cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR
    launches, outputs, keep = {}, {}, []  # keep: set_args does not hold the buffers
    for lanes in lane_counts:
        program = cl.Program(ctx, bench_source(lanes)).build(options=["-cl-std=CL1.2"])
        for builtin, case, vector, serial, footprint in CASES:
            bufs = [cl.Buffer(ctx, ro, hostbuf=a) for a in builtin_inputs(n, footprint)]
            keep.append(bufs)
            for code, name in (("vector", vector), ("serial", serial)):
                if name is None:
                    continue
                out = cl.Buffer(ctx, cl.mem_flags.WRITE_ONLY, n * 4)
                kernel = cl.Kernel(program, name)
                kernel.set_args(*bufs, out)
                launches[lanes, builtin, case, code] = (
                    lambda k=kernel, size=n // lanes: cl.enqueue_nd_range_kernel(
                        queue, k, (size,), (GROUP,)))
                outputs[lanes, builtin, case, code] = out
    best = fastest_round(launches, rounds)
    host = {}
    for key, buf in outputs.items():
        host[key] = np.empty(n, np.float32)
        cl.enqueue_copy(queue, host[key], buf)
    queue.finish()
    rows = []
    for lanes in lane_counts:
        for builtin, case, _, serial, _ in CASES:
            v = best[lanes, builtin, case, "vector"]
            row = {"lanes": lanes, "builtin": builtin, "case": case, "calls": n,
                   "vector_s": v.median_s, "vector_mcalls_per_s": n / v.median_s / 1e6}
            if serial is not None:
                s = best[lanes, builtin, case, "serial"]
                diff = np.abs(host[lanes, builtin, case, "vector"]
                              - host[lanes, builtin, case, "serial"]).max()
                row.update(serial_s=s.median_s, serial_mcalls_per_s=n / s.median_s / 1e6,
                           speedup=s.median_s / v.median_s, max_abs_diff=float(diff))
            rows.append(row)
    return {"rows": rows}


def ground_truth(device, size: int, spp: int, calls_per_s: dict, rounds: int) -> dict:
    """Seconds of the GT_SHADER render at size^2 x 5 views x spp, scaled to the protocol."""
    views = view_set("paper", size, size)
    truth_spp = Protocol().spp_truth
    scale = (256 * 256) / (size * size) * truth_spp / spp
    root = from_source(GT_SHADER).root
    vector = ShaderProgram(root, device)
    with mock.patch.object(clbl.render, "program_source", serial_program_source):
        serial = ShaderProgram(root, device)
    assert "clbl_serial_gabor(" in serial.source and "clbl_serial_gabor(" not in vector.source
    seed = SEEDS["ground_truth"]
    out = {"shader": GT_SHADER, "size": size, "spp": spp, "views": len(views),
           "truth_spp": truth_spp, "scale": scale}
    launches = {code: program.launch_ss(views, spp, seed)
                for code, program in (("vector", vector), ("serial", serial))}
    images = {code: read(launch()) for code, (launch, read) in launches.items()}  # + warm-up
    timings = fastest_round({code: launch for code, (launch, _) in launches.items()}, rounds,
                            warmup=0, repeats=3)  # interleaved, the fastest kept (as the builtins)
    best = {code: t.median_s for code, t in timings.items()}
    calls = GT_CALLS * 256 * 256 * len(views) * truth_spp
    for code, t in best.items():
        out[code] = {"measured_s": t, "estimate_truth_s": t * scale,
                     "from_calls_per_s_s": calls / (calls_per_s[code] * 1e6)}
    out["speedup"] = out["serial"]["measured_s"] / out["vector"]["measured_s"]
    out["max_abs_diff"] = float(np.abs(images["vector"] - images["serial"]).max())
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=32768, help="points per builtin launch")
    add_lane_arguments(parser, "1,16")
    parser.add_argument("--gt-size", type=int, default=128, help="ground-truth view size")
    parser.add_argument("--gt-spp", type=int, default=16,
                        help="ground-truth samples measured (multiple of 16)")
    parser.add_argument("--json", type=Path, default=ROOT / "out" / "bench" / "noise.json")
    args = parser.parse_args(argv)
    lane_counts = parse_lane_counts(parser, args)
    step = max(lane_counts) * GROUP
    if args.n % step:
        parser.error(f"--n must be a multiple of {step}")
    if args.gt_spp % DEFAULT_LANES:
        parser.error(f"--gt-spp must be a multiple of {DEFAULT_LANES}")

    device = get_device()
    print(f"device: {device.description}; {args.n} points per launch")
    builtins = builtin_rates(device, args.n, lane_counts, args.rounds)
    rows = []
    for r in builtins["rows"]:
        serial = "serial_mcalls_per_s" in r
        rows.append([r["builtin"], r["case"], str(r["lanes"]), f"{r['vector_mcalls_per_s']:.2f}",
                     f"{r['serial_mcalls_per_s']:.2f}" if serial else "-",
                     f"{r['speedup']:.1f}x" if serial else "-",
                     f"{r['max_abs_diff']:.1e}" if serial else "-"])
    print("\nbuiltin throughput, Mcalls/s (vector: lane arithmetic; serial: the former loop over"
          " the lanes)")
    print(table(["builtin", "case", "lanes", "vector", "serial", "vector/serial", "max |diff|"],
                rows))

    rate = {code: next(r[f"{code}_mcalls_per_s"] for r in builtins["rows"]
                       if r["builtin"] == "gabor" and r["lanes"] == DEFAULT_LANES)
            for code in ("vector", "serial")}
    gt = ground_truth(device, args.gt_size, args.gt_spp, rate, args.rounds)
    print(f"\nground truth of a shader with {GT_CALLS} gabor calls (lanes={DEFAULT_LANES}):"
          f" measured {args.gt_size}x{args.gt_size} x {gt['views']} views x {args.gt_spp} spp,"
          f" scaled x{gt['scale']:.0f} to 256x256 x {gt['views']} views x {gt['truth_spp']} spp")
    rows = [[code, f"{gt[code]['measured_s']:.3f}", f"{gt[code]['estimate_truth_s']:.0f}",
             f"{gt[code]['from_calls_per_s_s']:.0f}"] for code in ("vector", "serial")]
    print(table(["code", "measured s", "2048-spp truth s", "from calls/s"], rows))
    print(f"speedup {gt['speedup']:.1f}x; max |vector - serial| over the image"
          f" {gt['max_abs_diff']:.1e}")

    report = {
        "device": device.description,
        "host": {"machine": platform.machine(), "processor": platform.processor(),
                 "cpus": os.cpu_count(), "python": platform.python_version(),
                 "numpy": np.__version__},
        "n": args.n, "lane_counts": lane_counts, "default_lanes": DEFAULT_LANES,
        "timing": f"builtins: median device time (profiling events) of 5 launches after 1"
                  f" warm-up, fastest of {args.rounds} interleaved rounds; ground truth: median"
                  f" of 3 launches after 1 warm-up, fastest of {args.rounds} interleaved rounds",
        "builtins": builtins["rows"], "ground_truth": gt,
    }
    write_json(args.json, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
