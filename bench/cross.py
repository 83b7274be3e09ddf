"""The footprint's cross term in products of periodic factors (clbl.bandlimit.cross): error and
cost of replace-all without it (the separable blur) and with it at each number of harmonics
kept per periodic part.

    python bench/cross.py [--shaders checker,brick] [--files a.glsl,...] [--kept 0,3,5]
                          [--kernel tent] [--widths gradient] [--size 128] [--json PATH]

Per shader (the suite by name, or corpus files with their ``// clbl:`` options), every
candidate replaced (``--widths``), built once per ``--kept`` (0 is the separable blur),
all evaluated in one run by the protocol on the paper and held-out views against the 2048-spp
truth.  Prints each one's RMSE over the 16-spp error on each view set and its kernel time over
the 1-spp render (one run: the times shift if the machine is busy), and writes JSON (default
``out/bench/cross.json``).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from clbl.bandlimit import cross  # noqa: E402
from clbl.bandlimit.transform import bandlimit  # noqa: E402
from clbl.protocol import Protocol, evaluate  # noqa: E402
from clbl.render import ShaderProgram  # noqa: E402
from clbl.scene import view_set  # noqa: E402

from _table import (load_shader, replace_all_parser, shader_paths, table,  # noqa: E402
                    write_json)  # (bench/, beside this script)


def main(argv=None) -> int:
    ap = replace_all_parser(__doc__, "checker,brick", "cross")
    ap.add_argument("--kept", default=f"0,{cross.KEPT},5")
    args = ap.parse_args(argv)
    counts = [int(h) for h in args.kept.split(",")]
    paths = shader_paths(args)
    sets = {"paper": view_set("paper", args.size, args.size),
            "heldout": view_set("heldout", args.size, args.size)}
    protocol = dataclasses.replace(Protocol(), compare_baselines=False)
    rows, records, default = [], [], cross.KEPT
    for path in paths:
        started = time.perf_counter()
        shader = load_shader(path)
        programs = {}
        try:
            for h in counts:
                cross.KEPT = h  # (read when the blur is built)
                programs[f"h{h}"] = ShaderProgram(
                    bandlimit(shader.root, "all", args.kernel, args.widths).root)
        finally:
            cross.KEPT = default
        record = {"shader": path.stem, "over_baseline": {}, "over_1spp_time": {}}
        for label, views in sets.items():
            ev = evaluate(shader, views, protocol, variants=programs)
            base = ev.rmse[protocol.baseline]
            record["over_baseline"][label] = {m: ev.rmse[m] / base for m in programs}
            if label == "paper":
                ratio = ev.metrics()["time_ratio"]
                record["over_1spp_time"] = {m: ratio[f"{m}_over_1spp"] for m in programs}
        record["seconds"] = time.perf_counter() - started
        records.append(record)
        rows.append([path.stem] + [
            f"{record['over_baseline']['paper'][m]:.2f} / "
            f"{record['over_baseline']['heldout'][m]:.2f} ({record['over_1spp_time'][m]:.1f})"
            for m in programs])
        print(f"# {path.stem}: {record['seconds']:.0f} s", file=sys.stderr, flush=True)
    print(f"RMSE / 16 spp, paper / held-out views (t / 1 spp); replace-all, {args.widths} "
          f"widths, {args.kernel}, {args.size}²; hK keeps K harmonics a part, h0 is the "
          "separable blur")
    print(table(["shader"] + [f"h{h}" for h in counts], rows))
    write_json(args.json, {"kernel": args.kernel, "widths": args.widths, "size": args.size,
                           "kept": counts, "rows": records})
    return 0


if __name__ == "__main__":
    sys.exit(main())
