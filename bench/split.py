"""The split rule against its parts: closed forms alone, points alone, and the closed forms
under part of the footprint at points carrying the rest (clbl.bandlimit.local.split).

    python bench/split.py [--shaders step,...] [--files a.glsl,...] [--widths gradient]
                          [--counts 2,4,8] [--kernel tent] [--size 128] [--json PATH]

Per shader (the suite by name, or corpus files with their ``// clbl:`` options), every
candidate replaced with the width model ``--widths`` (replace-all, no search), the shader by
the local sampling rule at each of ``--counts`` points, and the replace-all shader split at the
same counts, all evaluated by the protocol on the paper views against a 2048-spp truth.  Prints
each one's RMSE over the 16-spp error and its kernel time over the 1-spp render (one run each,
the times shift if the machine is busy), and writes JSON (default ``out/bench/split.json``).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from clbl.bandlimit.transform import bandlimit, sampled_shader, split_shader  # noqa: E402
from clbl.protocol import Protocol, evaluate  # noqa: E402
from clbl.render import ShaderProgram  # noqa: E402
from clbl.scene import view_set  # noqa: E402
from clbl.testing.metamorphic import SUITE  # noqa: E402  (the paper's eleven)

from _table import (load_shader, replace_all_parser, shader_paths, table,  # noqa: E402
                    write_json)  # (bench/, beside this script)


def main(argv=None) -> int:
    ap = replace_all_parser(__doc__, ",".join(SUITE), "split")
    ap.add_argument("--counts", default="2,4,8")
    args = ap.parse_args(argv)
    counts = [int(k) for k in args.counts.split(",")]
    paths = shader_paths(args)
    views = view_set("paper", args.size, args.size)
    protocol = dataclasses.replace(Protocol(), compare_baselines=False)
    methods = ["closed"] + [f"{rule} {k}" for rule in ("points", "split") for k in counts]
    rows, records = [], []
    for path in paths:
        started = time.perf_counter()
        shader = load_shader(path)
        closed = bandlimit(shader.root, "all", args.kernel, args.widths).root
        programs = {"closed": closed}
        for k in counts:
            programs[f"points {k}"] = sampled_shader(shader.root, k, args.kernel).root
            programs[f"split {k}"] = split_shader(closed, k, args.kernel).root
        names = {m: m.replace(" ", "_") for m in methods}  # (image names: no spaces)
        ev = evaluate(shader, views, protocol,
                      variants={names[m]: ShaderProgram(r) for m, r in programs.items()})
        ratio = ev.metrics()["time_ratio"]
        base = ev.rmse[protocol.baseline]
        record = {"shader": path.stem, "baseline_rmse": base,
                  "over_baseline": {m: ev.rmse[names[m]] / base for m in methods},
                  "over_1spp_time": {m: ratio[f"{names[m]}_over_1spp"] for m in methods},
                  "seconds": time.perf_counter() - started}
        records.append(record)
        best = min(methods, key=lambda m: record["over_baseline"][m])
        rows.append([path.stem] + [f"{record['over_baseline'][m]:.2f} "
                                   f"({record['over_1spp_time'][m]:.1f})" for m in methods]
                    + [best])
        print(f"# {path.stem}: {record['seconds']:.0f} s", file=sys.stderr, flush=True)
    print(f"RMSE / 16 spp (t / 1 spp); {args.widths} widths, {args.kernel}, paper views at "
          f"{args.size}²")
    print(table(["shader"] + methods + ["best"], rows))
    write_json(args.json, {"kernel": args.kernel, "widths": args.widths, "size": args.size,
                           "counts": counts, "rows": records})
    return 0


if __name__ == "__main__":
    sys.exit(main())
