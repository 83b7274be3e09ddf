"""The metamorphic corpus: does clbl band-limit every spelling of an idiom alike?

    python bench/metamorphic.py [--size 128] [--idioms checker,stripes,...] [--search]
                                [--search-size 64] [--spp-truth 2048] [--json PATH]

For every idiom of tests/metamorphic/ and every spelling of it, on the five paper views:
RMSE against the idiom's ground truth (its first spelling's, ``--spp-truth`` samples) of
1 spp, 16 spp and the band-limited shader (every candidate replaced, tent kernel, dataflow
widths), the ratio bl / 16spp, and with ``--search`` the quick search's final shader (at
``--search-size``, against the ground truth at that size).  Per idiom, the spread between
spellings, (max - min) / min of the bl RMSE (the Generality issue's goal: <= 5%), and the
(idiom, method) pairs that miss it beside ``KNOWN_FAILING``.

Prints a table and writes JSON (default ``out/bench/metamorphic.json``).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from clbl import jsontext  # noqa: E402
from clbl.device import get_device  # noqa: E402
from clbl.testing import metamorphic as M  # noqa: E402

from _table import table  # noqa: E402  (bench/, beside this script)


def _f(value: float, digits: int = 4) -> str:
    return f"{value:.{digits}f}" if math.isfinite(value) else "crash"


def _pct(value: float) -> str:
    return f"{100 * value:.1f}%" if math.isfinite(value) else "inf"


def rows_of(result: M.IdiomResult, search: bool) -> tuple[list[dict], dict]:
    methods = ["replace_all"] + (["search"] if search else [])
    outliers = {m: result.outliers(m) for m in methods}
    rows = []
    for s in result.spellings:
        r = {"idiom": result.idiom, "spelling": s.name,
             "rmse_1spp": s.rmse["1spp"], "rmse_16spp": s.rmse["16spp"],
             "rmse_bl": s.rmse.get("replace_all", math.nan)}
        r["bl_over_16spp"] = r["rmse_bl"] / r["rmse_16spp"]
        if search:
            r["rmse_search"] = s.rmse.get("search", math.nan)
            r["search_over_16spp"] = r["rmse_search"] / r["rmse_16spp"]
        r["outlier"] = [m for m in methods if s.name in outliers[m]]
        r["crashes"], r["nonfinite"] = s.crashes, s.nonfinite
        rows.append(r)
    summary = {"idiom": result.idiom, "spellings": len(result.spellings),
               "spread_bl": result.spread("replace_all"), "best_bl": result.best("replace_all"),
               "failing": [m for m in methods if outliers[m]]}
    if search:
        summary["spread_search"] = result.spread("search")
        summary["best_search"] = result.best("search")
    return rows, summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--idioms", default=",".join(M.idioms()))
    ap.add_argument("--search", action="store_true", help="also run the quick search")
    ap.add_argument("--search-size", type=int, default=64)
    ap.add_argument("--spp-truth", type=int, default=2048)
    ap.add_argument("--widths", default="dataflow", choices=["dataflow", "gradient"],
                    help="width model of the replace-all shaders")
    ap.add_argument("--json", type=Path, default=ROOT / "out/bench/metamorphic.json")
    args = ap.parse_args(argv)
    settings = M.Settings(size=args.size, spp_truth=args.spp_truth, widths=args.widths,
                          search_size=args.search_size)
    rows, summaries = [], []
    for idiom in args.idioms.split(","):
        start = time.perf_counter()
        result = M.measure_idiom(idiom, settings, search=args.search)
        r, summary = rows_of(result, args.search)
        rows += r
        summaries.append(summary)
        print(f"# {idiom}: {time.perf_counter() - start:.1f} s", file=sys.stderr)

    headers = ["idiom/spelling", "1spp", "16spp", "bl", "bl/16spp"]
    if args.search:
        headers += ["search", "search/16spp"]
    headers += ["miss"]
    lines = []
    for r in rows:
        cells = [f"{r['idiom']}/{r['spelling']}", _f(r["rmse_1spp"]), _f(r["rmse_16spp"]),
                 _f(r["rmse_bl"]), _f(r["bl_over_16spp"], 2)]
        if args.search:
            cells += [_f(r["rmse_search"]), _f(r["search_over_16spp"], 2)]
        cells.append(",".join("bl" if m == "replace_all" else m for m in r["outlier"]))
        lines.append(cells)
    print(table(headers, lines))
    print()
    sheaders = ["idiom", "spellings", "best bl", "spread bl"]
    if args.search:
        sheaders += ["best search", "spread search"]
    sheaders += ["known failing"]
    slines = []
    for s in summaries:
        cells = [s["idiom"], str(s["spellings"]), _f(s["best_bl"]), _pct(s["spread_bl"])]
        if args.search:
            cells += [_f(s["best_search"]), _pct(s["spread_search"])]
        known = [m for m in M.METHODS if M.known_failing(s["idiom"], m)]
        cells.append(",".join(known) or "-")
        slines.append(cells)
    print(table(sheaders, slines))
    measured = ("replace_all", "search") if args.search else ("replace_all",)
    failing = {(s["idiom"], m) for s in summaries for m in s["failing"]}
    known = {(i, m) for i, m in M.KNOWN_FAILING if m in measured and i in args.idioms.split(",")}
    passing = sum(1 for s in summaries for m in measured if (s["idiom"], m) not in failing)
    print(f"\nwithin {100 * M.TOLERANCE:.0f}% of the best spelling: {passing} of "
          f"{len(summaries) * len(measured)} (idiom, method) pairs")
    if failing - known:
        print(f"failing, not in KNOWN_FAILING: {sorted(failing - known)}")
    if known - failing:
        print(f"in KNOWN_FAILING, passing here: {sorted(known - failing)}")
    crashes = [(r["idiom"], r["spelling"], r["crashes"]) for r in rows if r["crashes"]]
    for idiom, name, c in crashes:
        print(f"crash: {idiom}/{name}: {c}")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(jsontext.dumps({
        "size": args.size, "spp_truth": args.spp_truth, "kernel": settings.kernel,
        "widths": settings.widths, "tolerance": M.TOLERANCE,
        "search": {"preset": settings.search_preset, "size": args.search_size}
        if args.search else None,
        "device": get_device().description, "rows": rows, "idioms": summaries,
        "failing": sorted(failing), "known_failing": sorted(M.KNOWN_FAILING)},
        indent=2) + "\n")
    print(f"wrote {args.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
