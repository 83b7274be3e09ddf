"""Width-model ablation: every named width model (clbl.bandlimit.widths.CHOICES: dataflow,
gradient, curvature, moments) on the suite shaders.

    python bench/moments.py [--shaders step,...] [--kernel tent] [--views paper] [--size 256]
                            [--truth-spp 2048] [--search OUT ...] [--json PATH]

Every candidate node of each shader is replaced (replace-all, no search, no fitted widths), once
per width model, and evaluated by the protocol against its 2048-spp ground truth on the view set
(the same views, sampler and timing as ``clbl render``): each model's RMSE over the 16-spp
baseline's (below 1: better than 16 spp), and its kernel time over the 1-spp render (the cost of
band-limiting, width computation included).

``--search OUT`` adds the search's mix from a finished ``clbl sweep configs/moments.yaml -o OUT``
(a choice of width models per node at the paper's budget, the same protocol): its RMSE over
16 spp, its cost over 1 spp and how many of its replaced nodes took each model.  A search is
too long to run here (minutes to half an hour a shader), so the bench reads the sweep's
records rather than repeating them.  Prints a table and writes JSON (default
``out/bench/moments.json``).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from clbl.bandlimit.transform import bandlimit  # noqa: E402
from clbl.bandlimit.widths import CHOICES, SEARCHABLE  # noqa: E402
from clbl.experiments.sweep_store import collect  # noqa: E402
from clbl.protocol import Protocol, baseline_name, evaluate  # noqa: E402
from clbl.render import ShaderProgram  # noqa: E402
from clbl.scene import view_set  # noqa: E402
from clbl.shader import load  # noqa: E402
from clbl.testing.metamorphic import SUITE  # noqa: E402  (the paper's eleven)

from _table import table, write_json  # noqa: E402  (bench/, beside this script)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shaders", default=",".join(SUITE))
    ap.add_argument("--kernel", default="tent")
    ap.add_argument("--views", default="paper")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--truth-spp", type=int, default=2048)
    ap.add_argument("--search", type=Path, action="append", default=[],
                    help="a finished sweep of configs/moments.yaml: add the search's mix "
                         "(repeatable; a later sweep's job replaces an earlier one's)")
    ap.add_argument("--json", type=Path, default=ROOT / "out" / "bench" / "moments.json")
    args = ap.parse_args(argv)
    searched = {}
    for out in args.search:
        searched |= {name: mix | {"sweep": str(out)} for name, mix in _searched(out).items()}
    views = view_set(args.views, args.size, args.size)
    protocol = dataclasses.replace(Protocol(), spp_truth=args.truth_spp, compare_baselines=False)
    rows, records = [], []
    for name in args.shaders.split(","):
        shader = load(ROOT / "shaders" / f"{name}.glsl")
        started = time.perf_counter()
        variants = {m: ShaderProgram(bandlimit(shader.root, "all", args.kernel, m).root)
                    for m in CHOICES}
        ev = evaluate(shader, views, protocol, variants=variants)
        m = ev.metrics()
        base = ev.rmse[protocol.baseline]
        record = {"shader": name, "rmse": ev.rmse, "baseline": protocol.baseline,
                  "over_baseline": {k: ev.rmse[k] / base for k in CHOICES},
                  "over_1spp_time": {k: m["time_ratio"][f"{k}_over_1spp"] for k in CHOICES},
                  "seconds": time.perf_counter() - started}
        mix = searched.get(name)
        if mix is not None:
            record["search"] = mix
        records.append(record)
        best = min(CHOICES, key=lambda k: ev.rmse[k])
        rows.append([name, f"{base:.4f}"]
                    + [f"{record['over_baseline'][k]:.3f}" for k in CHOICES]
                    + [f"{record['over_1spp_time'][k]:.2f}" for k in CHOICES] + [best]
                    + ([] if not searched else [_mix_cells(mix)]))
        print(f"# {name}: {record['seconds']:.0f} s", file=sys.stderr, flush=True)
    headers = (["shader", f"{protocol.baseline} RMSE"] + [f"{k} / 16spp" for k in CHOICES]
               + [f"{k} t/1spp" for k in CHOICES] + ["best"]
               + ([] if not searched else [f"search mix / 16spp, t/1spp (nodes: "
                                           f"{'+'.join(SEARCHABLE)})"]))
    print(f"replace-all, {args.kernel} kernel, {args.views} views at {args.size}, "
          f"truth {args.truth_spp} spp")
    print(table(headers, rows))
    write_json(args.json, {"kernel": args.kernel, "views": args.views,
                           "size": args.size, "rows": records})
    return 0


def _searched(out: Path) -> dict[str, dict]:
    """Per shader, what the sweep's search found: its RMSE over its baseline's, its time over
    1 spp, and its replaced nodes' models."""
    found = {}
    for result in collect(out).values():
        if not isinstance(result, dict) or "rmse" not in result:
            continue
        widths = result.get("search_widths", [])
        if len(widths) < 2:
            raise SystemExit(f"{out}: job {result.get('name')} searched with widths {widths}: "
                             "no choice of models (configs/moments.yaml)")
        models = list((result["search"].get("width_models") or {}).values())
        method = baseline_name(result["spp_baseline"])  # the baseline's images: "16spp"
        found[result["name"]] = {
            "over_baseline": result["rmse"]["bl"] / result["rmse"][method],
            "over_baseline_heldout": (result["rmse_heldout"]["bl"]
                                      / result["rmse_heldout"][method]),
            "over_1spp_time": result["time_ratio"]["bl_over_1spp"],
            "models": {m: models.count(m) for m in SEARCHABLE},
            "search_s": result["search"]["wall_s"]}
    return found


def _mix_cells(mix: dict | None) -> str:
    if mix is None:
        return "(not in the sweep)"
    n = mix["models"]
    return (f"{mix['over_baseline']:.3f}, {mix['over_1spp_time']:.2f} "
            f"({'+'.join(str(n[m]) for m in SEARCHABLE)})")


if __name__ == "__main__":
    sys.exit(main())
