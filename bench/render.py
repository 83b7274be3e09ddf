"""Render throughput: the 16-spp OpenCL kernel against the numpy interpreter, and a lane sweep.

    python bench/render.py [--size 256] [--json PATH] [--spp 16] [--lanes 1,2,4,8,16]

For every example shader in ``shaders/``:

* **kernel** -- Msamples/s of the ``spp``-sample Gaussian-filtered render kernel
  (``ShaderProgram.launch_ss``) on the five ``"paper"`` views at ``size`` x ``size``,
  timed from OpenCL profiling events with :func:`clbl.metrics.timing.time_kernel`
  (median of 5 after a warm-up; ``--rounds`` interleaved rounds over all shaders and
  lane counts, the fastest round kept, so that load from other processes on a shared
  machine does not land on one configuration only). A sample includes the scene (ray, plane hit, uv,
  footprint) and the Box-Muller offset, not only the shader.
* **numpy** -- Msamples/s of :func:`clbl.lang.interp.evaluate` on the scene inputs of
  ``spp`` samples per pixel of one ``size`` x ``size`` view (the inputs are precomputed;
  only the shader is timed), best of 3 with ``time.perf_counter``.
* **numpy+scene** -- the same but timing the whole numpy pipeline the kernel mirrors:
  sample offsets, scene inputs and the shader (a fairer end-to-end comparison, since
  the kernel's samples include the scene).
* **ratio** -- kernel / numpy throughput (shader only).
* **lanes** -- the kernel's Msamples/s at each lane count (``--lanes``); the default
  lane count (``clbl.codegen.opencl.DEFAULT_LANES``) should be the fastest or close to it.

Prints both tables and writes JSON (default ``out/bench/render.json``). Times are device
times on the selected OpenCL device (PoCL by default, ``CLBL_DEVICE`` to change) and are
meant to be compared as ratios within one run.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from clbl.codegen.opencl import DEFAULT_LANES  # noqa: E402
from clbl.device import get_device  # noqa: E402
from clbl.metrics.timing import fastest_round  # noqa: E402
from clbl.lang.interp import evaluate  # noqa: E402
from clbl.render import ShaderProgram  # noqa: E402
from clbl.scene import (  # noqa: E402
    SEEDS, pixel_centers, pixel_sample_offsets, sample_pattern, scene_inputs, view_set,
)
from clbl.shader import load  # noqa: E402

from _table import (  # noqa: E402  (bench/, beside this script)
    add_lane_arguments, lane_counts as parse_lane_counts, table, write_json,
)

SEED = SEEDS["baseline"]
SIGMA_PX = 0.5  # RenderSettings' default


def kernel_rates(shaders: dict, views, spp: int, lane_counts, rounds: int) -> dict:
    """Msamples/s per (shader, lanes). Every configuration is timed once per round, rounds
    interleaving all configurations, and the fastest round's median is kept: on a shared
    machine a burst of other load then slows one round, not one configuration."""
    launches = {}
    for name, shader in shaders.items():
        for lanes in lane_counts:
            program = ShaderProgram(shader.root, lanes=lanes)
            launches[name, lanes] = program.launch_ss(views, spp, SEED)[0]
    samples = len(views) * views[0].width * views[0].height * spp
    best = fastest_round(launches, rounds)
    return {key: {"lanes": key[1], "samples": samples, "median_s": t.median_s, "min_s": t.min_s,
                  "msamples_per_s": samples / t.median_s / 1e6} for key, t in best.items()}


def numpy_inputs(view, spp: int) -> dict[str, np.ndarray]:
    """Scene inputs at the exact sample positions the kernel uses for one view."""
    w, h = view.width, view.height
    offsets = pixel_sample_offsets(sample_pattern(spp, SEED), SEED, np.arange(w * h), SIGMA_PX)
    cx, cy = pixel_centers(w, h)
    x = (cx[:, None] + offsets[..., 0]).ravel()
    y = (cy[:, None] + offsets[..., 1]).ravel()
    return scene_inputs(view.camera, w, h, x, y)


def _best_of(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def numpy_rate(shader, inputs: dict[str, np.ndarray]) -> dict:
    args = {name: inputs[name] for name in shader.checked.inputs}
    samples = len(inputs["hit"])
    best = _best_of(lambda: evaluate(shader.checked, args))
    return {"samples": samples, "best_s": best, "msamples_per_s": samples / best / 1e6}


def numpy_pipeline_rate(shader, view, spp: int) -> dict:
    def run():
        inputs = numpy_inputs(view, spp)
        evaluate(shader.checked, {name: inputs[name] for name in shader.checked.inputs})

    samples = view.width * view.height * spp
    best = _best_of(run)
    return {"samples": samples, "best_s": best, "msamples_per_s": samples / best / 1e6}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=256, help="view width and height (pixels)")
    parser.add_argument("--spp", type=int, default=16, help="samples per pixel")
    add_lane_arguments(parser, "1,4,8,16")
    parser.add_argument("--json", type=Path, default=ROOT / "out" / "bench" / "render.json")
    args = parser.parse_args(argv)
    lane_counts = parse_lane_counts(parser, args)

    device = get_device()
    views = view_set("paper", args.size, args.size)
    inputs = numpy_inputs(views[0], args.spp)
    paths = sorted((ROOT / "shaders").glob("*.glsl"))
    print(f"device: {device.description}; {len(views)} paper views at {args.size}x{args.size},"
          f" {args.spp} spp; numpy on {len(inputs['hit'])} samples of one view")

    shaders = {path.stem: load(path) for path in paths}
    rates = kernel_rates(shaders, views, args.spp, lane_counts, args.rounds)
    results = {}
    for name, shader in shaders.items():
        sweep = {n: rates[name, n] for n in lane_counts}
        npy = numpy_rate(shader, inputs)
        pipeline = numpy_pipeline_rate(shader, views[0], args.spp)
        kernel = sweep[DEFAULT_LANES]
        best = max(sweep.values(), key=lambda r: r["msamples_per_s"])
        results[name] = {
            "kernel": kernel, "numpy": npy, "numpy_with_scene": pipeline,
            "ratio": kernel["msamples_per_s"] / npy["msamples_per_s"],
            "ratio_with_scene": kernel["msamples_per_s"] / pipeline["msamples_per_s"],
            "lanes": {str(n): r for n, r in sweep.items()},
            "best_lanes": best["lanes"],
            "default_vs_best": kernel["msamples_per_s"] / best["msamples_per_s"],
        }

    rows = [[name, f"{r['kernel']['msamples_per_s']:.1f}", f"{r['numpy']['msamples_per_s']:.1f}",
             f"{r['ratio']:.2f}x", f"{r['numpy_with_scene']['msamples_per_s']:.2f}",
             f"{r['ratio_with_scene']:.0f}x"] for name, r in results.items()]
    print(f"\n{args.spp}-spp kernel (lanes={DEFAULT_LANES}) vs numpy interpreter, Msamples/s")
    print(table(["shader", "kernel", "numpy", "kernel/numpy", "numpy+scene",
                 "kernel/(numpy+scene)"], rows))

    rows = [[name] + [f"{r['lanes'][str(n)]['msamples_per_s']:.1f}" for n in lane_counts]
            + [str(r["best_lanes"]), f"{r['default_vs_best']:.2f}"]
            for name, r in results.items()]
    print(f"\nlane sweep of the {args.spp}-spp kernel, Msamples/s")
    print(table(["shader"] + [f"lanes={n}" for n in lane_counts]
                + ["best", f"{DEFAULT_LANES}/best"], rows))

    report = {
        "device": device.description,
        "host": {"machine": platform.machine(), "processor": platform.processor(),
                 "cpus": os.cpu_count(), "python": platform.python_version(),
                 "numpy": np.__version__},
        "size": args.size, "spp": args.spp, "views": [v.name for v in views], "seed": SEED,
        "default_lanes": DEFAULT_LANES, "lane_counts": lane_counts,
        "timing": f"kernel: median device time (profiling events) of 5 launches after 1"
                  f" warm-up, fastest of {args.rounds} interleaved rounds; numpy: best wall"
                  " time of 3 evaluate() calls on precomputed scene inputs; numpy_with_scene:"
                  " best of 3 of sample offsets + scene_inputs + evaluate",
        "shaders": results,
    }
    write_json(args.json, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
