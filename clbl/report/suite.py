"""The report of a sweep: every job's result beside the paper's Table 2
(Dorn et al. 2015), as HTML (self-contained), CSV and Markdown."""

from __future__ import annotations

import csv
import html
import io
import json
from importlib import resources
from pathlib import Path

from clbl.report import plots
from clbl.report.html import STYLE, img_tag
from clbl.report.outputs import write_text

COLUMNS = ["job", "shader", "kernel", "seed", "rmse_1spp", "rmse_16spp", "rmse_bl",
           "ratio_ours", "ratio_paper", "heldout_ratio_ours", "speedup_ours", "speedup_paper",
           "chosen", "search_s"]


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
        p = paper.get(r["name"], {})
        out.append({
            "job": job, "shader": r["name"], "kernel": r["kernel"], "seed": r["seed"],
            "rmse_1spp": r["rmse"]["1spp"], "rmse_16spp": r["rmse"]["16spp"],
            "rmse_bl": r["rmse"]["bl"], "ratio_ours": r["rmse"]["bl"] / r["rmse"]["16spp"],
            "ratio_paper": _float(p.get("l2_ratio_bl_over_ss16")),
            "heldout_ratio_ours": r["rmse_heldout"]["bl"] / r["rmse_heldout"]["16spp"],
            "speedup_ours": r["time_ratio"]["ss16_over_bl"],
            "speedup_paper": _float(p.get("speedup_vs_ss16")),
            "chosen": " ".join(map(str, r["chosen"])), "search_s": r["search"]["wall_s"],
        })
    return out


def _cell(v) -> str:
    if v is None:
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
    return (f"{below} of {n} at or below the 16-spp error (the paper: {paper_below} of "
            f"{len(paper)} with a ratio); {fast} of {n} at least 8x faster than 16 spp.")


def markdown(table: list[dict]) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(_cell(r[c]) for c in COLUMNS) + " |" for r in table]
    return "\n".join(lines) + "\n" + (f"\n{goals(table)}\n" if table else "")


def csv_text(table: list[dict]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, COLUMNS)
    writer.writeheader()
    writer.writerows(table)
    return buf.getvalue()


def _first_views(out: Path, table: list[dict]) -> list[str]:
    """Each job's first training view: ground truth, 1 spp, 16 spp, clbl, error."""
    parts = []
    for r in table:
        views = sorted((out / "jobs" / r["job"] / "training").glob("*"))
        if not views:
            continue
        figs = [img_tag((views[0] / f"{m}.png").read_bytes(), f"{r['job']} {label}")
                for m, label in (("truth", "ground truth"), ("1spp", "1 spp"),
                                 ("16spp", "16 spp"), ("bl", "clbl"),
                                 ("bl_gl", "clbl GLSL in OpenGL"), ("bl_error", "clbl error"),
                                 ("16spp_error", "16 spp error"))
                if (views[0] / f"{m}.png").exists()]
        log = out / "jobs" / r["job"] / "log.jsonl"
        if log.exists():
            entries = [json.loads(line) for line in log.read_text().splitlines() if line]
            if entries:
                figs.append(img_tag(plots.convergence(entries, f"{r['job']}: search"),
                                    "search convergence", pixelated=False))
        parts.append(f"<h3>{html.escape(r['job'])} ({html.escape(views[0].name)}; all views "
                     f"in <a href='jobs/{html.escape(r['job'])}/index.html'>its report</a>)</h3>"
                     "<div>" + "".join(figs) + "</div>")
    return parts


def write_suite_report(results: dict[str, dict], out: Path, title: str) -> Path:
    """``results``: job id → experiment summary (as run_experiment returns)."""
    table = rows(results)
    write_text(out / "summary.csv", csv_text(table))
    write_text(out / "summary.md", markdown(table))
    head = "".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS)
    body = "".join(
        "<tr>" + "".join(
            f"<td><a href='jobs/{html.escape(r['job'])}/index.html'>{html.escape(r['job'])}</a>"
            f"</td>" if c == "job" else f"<td>{html.escape(_cell(r[c]))}</td>" for c in COLUMNS)
        + "</tr>" for r in table)
    parts = [f"<!doctype html><meta charset='utf-8'><title>{html.escape(title)}</title>"
             f"<style>{STYLE}</style><h1>{html.escape(title)}</h1>",
             "<p>ratio = RMSE of the band-limited shader / RMSE of 16 spp, against the "
             "2048-sample ground truth (ours: RMSE over pixels, channels and the 5 training "
             "views; the paper: mean per-pixel RGB L2). speedup = kernel time of 16 spp / "
             "band-limited, measured in the same run (ours: OpenCL profiling on the CPU; the "
             "paper: an NVIDIA GPU). held-out: the same ratio on views the search never saw. "
             "Also as <a href='summary.csv'>CSV</a> and <a href='summary.md'>Markdown</a>.</p>",
             f"<table><tr>{head}</tr>{body}</table>", f"<p>{html.escape(goals(table))}</p>"]
    if table:
        parts.append(img_tag(plots.ratios(table, "L2 ratio against 16 spp"), "ratios",
                             pixelated=False))
    parts += _first_views(out, table)
    path = out / "index.html"
    write_text(path, "\n".join(parts))
    return path
