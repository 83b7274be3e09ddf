"""The report of a sweep: every job's result beside the paper's Table 2
(Dorn et al. 2015), as HTML (images linked from the job folders), CSV and Markdown.

Each job is compared with its own supersampled baseline (``protocol.spp_baseline``,
16 by default): its RMSE goes in the column named for it (``rmse_16spp``, ``rmse_4spp``,
one column per baseline the sweep uses), and the ratios divide by it.  The paper's
ratios are against 16 spp, so they are shown only beside 16-spp jobs."""

from __future__ import annotations

import csv
import html
import io
import json
from importlib import resources
from pathlib import Path

from clbl.protocol import baseline_name, baseline_spp, other_baseline, shades_name, speedup_name
from clbl.report import plots
from clbl.report.html import STYLE, href, img_link, img_tag
from clbl.report.outputs import write_text

PAPER_SPP = 16  # the paper's Table 2 compares with 16 spp
# the baseline's RMSE columns go after rmse_1spp, one per baseline spp in the table
_HEAD = ["job", "shader", "geometry", "kernel", "seed", "rmse_1spp"]
# ratio_other: against the kind of baseline not chosen (the paper's random one by default);
# speedup_shades: n one-sample shades' time over clbl's, the cross-check of speedup_ours
# flip_/ssim_baseline: mean FLIP and SSIM of the job's baseline (results from before the
# perceptual metrics have none)
# equal_cost_spp: the samples a supersampler takes in bl's time (bl_over_1spp rounded up);
# ratio_equal_cost / heldout_/flip_: bl's RMSE (FLIP) over that supersampler's
_TAIL = ["rmse_bl", "ratio_ours", "ratio_other", "ratio_paper", "heldout_ratio_ours",
         "equal_cost_spp", "ratio_equal_cost", "heldout_ratio_equal_cost", "flip_ratio_equal_cost",
         "flip_baseline", "flip_bl", "ssim_baseline", "ssim_bl", "flicker_baseline",
         "flicker_bl", "speedup_ours", "speedup_shades", "bl_over_1spp", "speedup_paper", "chosen",
         "search_s"]
COLUMNS = _HEAD + [f"rmse_{baseline_name(PAPER_SPP)}"] + _TAIL  # a sweep of 16-spp jobs


def columns(table: list[dict]) -> list[str]:
    """The table's columns: one baseline RMSE column per baseline its jobs use."""
    spps = sorted({r["spp_baseline"] for r in table}) or [PAPER_SPP]
    return _HEAD + [f"rmse_{baseline_name(n)}" for n in spps] + _TAIL


def paper_table() -> dict[str, dict]:
    """The paper's Table 2 by shader name (comment lines skipped)."""
    text = resources.files("clbl.report").joinpath("dorn2015_table2.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    return {r["shader"]: r for r in rows}


def _float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def rows(results: dict[str, dict]) -> list[dict]:
    """One row per job, in the paper's Table 2 order of shaders (others after), then by id."""
    paper = paper_table()
    rank = {name: i for i, name in enumerate(paper)}
    out = []
    for job, r in sorted(results.items(), key=lambda item: (rank.get(item[1]["name"], len(rank)),
                                                            item[0])):
        n = baseline_spp(r["rmse"])
        base = baseline_name(n)
        geometry = r.get("geometry", "plane")  # (results from before geometries: the plane)
        # the paper's figures are the plane's
        p = paper.get(r["name"], {}) if n == PAPER_SPP and geometry == "plane" else {}
        out.append({
            "job": job, "shader": r["name"], "geometry": geometry, "kernel": r["kernel"],
            "seed": r["seed"],
            "spp_baseline": n, "rmse_1spp": r["rmse"]["1spp"], f"rmse_{base}": r["rmse"][base],
            "rmse_bl": r["rmse"]["bl"], "ratio_ours": _ratio(r["rmse"]["bl"], r["rmse"][base]),
            "ratio_paper": _float(p.get("l2_ratio_bl_over_ss16")),
            "heldout_ratio_ours": _ratio(r["rmse_heldout"]["bl"], r["rmse_heldout"][base]),
            "flip_baseline": r.get("flip", {}).get(base), "flip_bl": r.get("flip", {}).get("bl"),
            "ssim_baseline": r.get("ssim", {}).get(base), "ssim_bl": r.get("ssim", {}).get("bl"),
            # the mean over the job's camera paths (scene.motion; none without)
            "flicker_baseline": r.get("flicker", {}).get(base),
            "flicker_bl": r.get("flicker", {}).get("bl"),
            "speedup_ours": r["time_ratio"][speedup_name(n, "bl")],
            # results from before the other baseline and the cross-check have neither
            "ratio_other": _maybe_ratio(r["rmse"]["bl"], r["rmse"].get(
                other_baseline(n, r.get("baseline", "stratified")))),
            "speedup_shades": r["time_ratio"].get(shades_name(n, "bl")),
            "bl_over_1spp": r["time_ratio"].get("bl_over_1spp"),
            "speedup_paper": _float(p.get("speedup_vs_ss16")),
            "chosen": " ".join(map(str, r["chosen"])), "search_s": r["search"]["wall_s"],
        } | _equal_cost(r))
    return out


def _equal_cost(r: dict) -> dict:
    """bl against the supersampler of its own cost (results from before it have none)."""
    train, held = r.get("equal_cost", {}).get("bl"), r.get("equal_cost_heldout", {}).get("bl")
    if train is None:
        return {}
    return {"equal_cost_spp": train["spp"], "ratio_equal_cost": train["rmse_ratio"],
            "heldout_ratio_equal_cost": held["rmse_ratio"] if held else None,
            "flip_ratio_equal_cost": train["flip_ratio"]}


def _maybe_ratio(a: float, b: float | None) -> float | None:
    return None if b is None else _ratio(a, b)


def _ratio(a: float, b: float) -> float:
    """a / b; a zero baseline error (a shader every method renders exactly) gives 1 when
    ours is zero too, else infinity."""
    return a / b if b else (1.0 if a == 0 else float("inf"))


def _baseline_label(table: list[dict]) -> str:
    """What the ratios divide by: "16 spp", or "the baseline (4, 16 spp)" in a mixed sweep."""
    spps = sorted({r["spp_baseline"] for r in table}) or [PAPER_SPP]
    if len(spps) == 1:
        return f"{spps[0]} spp"
    return f"the baseline ({', '.join(map(str, spps))} spp)"


def _cell(v) -> str:
    if v is None or v == "":
        return "–"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def goals(table: list[dict]) -> str:
    """The suite's goals, counted: L2 at or below 16 spp, and at least 8x faster."""
    if not table:
        return ""
    n = len(table)
    below = sum(r["ratio_ours"] <= 1.0 for r in table)
    fast = sum(r["speedup_ours"] >= 8.0 for r in table)
    paper = [r for r in table if r["ratio_paper"] is not None]
    paper_below = sum(r["ratio_paper"] <= 1.0 for r in paper)
    label = _baseline_label(table)
    error = f"the {label.replace(' ', '-')} error" if label[0].isdigit() else f"the error of {label}"
    scored = [r for r in table if r.get("flip_bl") is not None]
    flip = (f" FLIP: {sum(r['flip_bl'] <= r['flip_baseline'] for r in scored)} of "
            f"{len(scored)} at or below {label}'s." if scored else "")
    moving = [r for r in table if r.get("flicker_bl") is not None]
    flicker = (f" Flicker: {sum(r['flicker_bl'] <= r['flicker_baseline'] for r in moving)} of "
               f"{len(moving)} at or below {label}'s." if moving else "")
    timed = [r for r in table if r.get("ratio_equal_cost") is not None]
    equal = (f" At equal cost: {sum(r['ratio_equal_cost'] <= 1.0 for r in timed)} of "
             f"{len(timed)} at or below the supersampler of bl's own cost." if timed else "")
    return (f"{below} of {n} at or below {error} (the paper: {paper_below} of "
            f"{len(paper)} with a ratio); {fast} of {n} at least 8x faster than {label}."
            f"{equal}{flip}{flicker}")


def _md(text: str) -> str:
    """A Markdown table cell's text: a ``|`` cannot end the cell, nor ``<i>`` start HTML, nor a
    line break the row."""
    return (text.replace("\\", "\\\\").replace("|", "\\|").replace("<", "&lt;")
            .replace("\n", " ").replace("\r", " "))


def markdown(table: list[dict]) -> str:
    cols = columns(table)
    lines = ["| " + " | ".join(map(_md, cols)) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_md(_cell(r.get(c))) for c in cols) + " |" for r in table]
    return "\n".join(lines) + "\n" + (f"\n{goals(table)}\n" if table else "")


def _inert(value):
    """A CSV cell a spreadsheet shows as text: a string starting with = + - @ or a tab or CR
    would be run as a formula (``@SUM(1+1)``), so it gets a leading apostrophe; numbers stay."""
    if isinstance(value, str) and value[:1] in ("=", "+", "-", "@", "\t", "\r"):
        return "'" + value
    return value


def csv_text(table: list[dict]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, columns(table), extrasaction="ignore")
    writer.writeheader()
    writer.writerows({k: _inert(v) for k, v in row.items()} for row in table)
    return buf.getvalue()


def _first_views(out: Path, table: list[dict]) -> list[str]:
    """Each job's first training view: ground truth, 1 spp, its baseline, clbl, errors."""
    parts = []
    for r in table:
        views = sorted((out / "jobs" / r["job"] / "training").glob("*"))
        if not views:
            continue
        base, n = baseline_name(r["spp_baseline"]), r["spp_baseline"]
        figs = [img_link(views[0] / f"{m}.png", out, f"{r['job']} {label}")
                for m, label in (("truth", "ground truth"), ("1spp", "1 spp"),
                                 (base, f"{n} spp"), ("bl", "clbl"),
                                 ("bl_gl", "clbl GLSL in OpenGL"), ("bl_error", "clbl error"),
                                 (f"{base}_error", f"{n} spp error"), ("bl_flip", "clbl FLIP"),
                                 (f"{base}_flip", f"{n} spp FLIP"))
                if (views[0] / f"{m}.png").exists()]
        log = out / "jobs" / r["job"] / "log.jsonl"
        if log.exists():
            entries = [json.loads(line) for line in log.read_text().splitlines() if line]
            if entries and entries[0].get("mode") == "genetic":  # exhaustive: one dot
                figs.append(img_tag(plots.convergence(entries, f"{r['job']}: search"),
                                    "search convergence", pixelated=False))
        job, link = html.escape(r["job"]), href(f"jobs/{r['job']}")
        viewer = (f", <a href='{link}/viewer.html'>live viewer</a>"
                  if (out / "jobs" / r["job"] / "viewer.html").exists() else "")
        parts.append(f"<h3>{job} ({html.escape(views[0].name)}; all views "
                     f"in <a href='{link}/index.html'>its report</a>{viewer})</h3>"
                     "<div>" + "".join(figs) + "</div>")
    return parts


def write_suite_report(results: dict[str, dict], out: Path, title: str) -> Path:
    """``results``: job id → experiment summary (as run_experiment returns)."""
    table = rows(results)
    write_text(out / "summary.csv", csv_text(table))
    write_text(out / "summary.md", markdown(table))
    cols = columns(table)
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "".join(
        "<tr>" + "".join(
            f"<td><a href='{href('jobs/' + r['job'])}/index.html'>{html.escape(r['job'])}</a>"
            f"</td>" if c == "job" else f"<td>{html.escape(_cell(r.get(c)))}</td>" for c in cols)
        + "</tr>" for r in table)
    label = html.escape(_baseline_label(table))
    parts = [f"<!doctype html><meta charset='utf-8'><title>{html.escape(title)}</title>"
             f"<style>{STYLE}</style><h1>{html.escape(title)}</h1>",
             f"<p>ratio = RMSE of the band-limited shader / RMSE of {label}, against the "
             "ground truth (ours: RMSE over pixels, channels and the training "
             f"views; the paper: mean per-pixel RGB L2, against 16 spp, shown beside 16-spp "
             f"jobs only). speedup = kernel time of {label} / "
             "band-limited, measured in the same run (ours: OpenCL profiling on the CPU; the "
             "paper: an NVIDIA GPU). held-out: the same ratio on views the search never saw. "
             "equal cost: bl against the supersampler taking as many samples as bl costs "
             "one-sample shades (bl_over_1spp rounded up), RMSE and FLIP ratios. "
             "Also as <a href='summary.csv'>CSV</a> and <a href='summary.md'>Markdown</a>.</p>",
             f"<table><tr>{head}</tr>{body}</table>", f"<p>{html.escape(goals(table))}</p>"]
    if table:
        parts.append(img_tag(plots.ratios(table, f"L2 ratio against {_baseline_label(table)}"),
                             "ratios",
                             pixelated=False))
    parts += _first_views(out, table)
    path = out / "index.html"
    write_text(path, "\n".join(parts))
    return path
