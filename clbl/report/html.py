"""The HTML report of evaluations.  Images stay beside the report as files and are linked
(thumbnails open the full image), so a report of a whole suite opens at once; only the small
plots are embedded."""

from __future__ import annotations

import base64
import html
import urllib.parse
import os
from pathlib import Path

from clbl.metrics.bands import describe_loss
from clbl.metrics.nonfinite import describe
from clbl.protocol import Evaluation
from clbl.report import plots

STYLE = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 2em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
td, th { border: 1px solid #ccc; padding: 4px 8px; text-align: right; }
th { background: #f4f4f4; }
figure { display: inline-block; margin: 4px; text-align: center; }
figure img.px { width: 176px; height: 176px; image-rendering: pixelated; display: block; }
figcaption { font-size: 12px; }
"""


def img_tag(data: bytes, caption: str, pixelated: bool = True) -> str:
    """An embedded PNG with a caption: for plots, a few kilobytes each."""
    src = base64.b64encode(data).decode()
    cls = ' class="px"' if pixelated else ""
    return (f'<figure><img{cls} src="data:image/png;base64,{src}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def href(relative: str) -> str:
    """A relative path as an HTML attribute's URL: each segment percent-encoded (a ``#``, ``?``
    or ``%`` in a folder's name is part of the path, not a fragment or a query), then
    escaped for the attribute."""
    return html.escape(urllib.parse.quote(relative, safe="/"), quote=True)


def img_link(path: Path, report_dir: Path, caption: str, pixelated: bool = True) -> str:
    """A PNG beside the report, shown scaled and linked to its full size, by a relative path
    (the folder can be moved or served as it is)."""
    src = href(Path(os.path.relpath(path, report_dir)).as_posix())
    cls = ' class="px"' if pixelated else ""
    return (f'<figure><a href="{src}"><img{cls} src="{src}" loading="lazy" '
            f'alt="{html.escape(caption)}"></a>'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def summary_table(evals: list[Evaluation]) -> str:
    methods = [k for k in evals[0].rmse]
    head = "".join(f"<th>RMSE {html.escape(m)}</th>" for m in methods)
    rows = []
    for ev in evals:
        cells = "".join(f"<td>{ev.rmse[m]:.4f}</td>" for m in methods)
        ratio = ev.metrics()["time_ratio"]
        t = "".join(f"<td>{v:.1f}×</td>" for v in ratio.values())
        rows.append(f"<tr><th>{html.escape(ev.shader)}</th>{cells}{t}</tr>")
    tname = "".join(f"<th>time {html.escape(k.replace('_', ' '))}</th>" for k in
                    evals[0].metrics()["time_ratio"])
    return f"<table><tr><th>shader</th>{head}{tname}</tr>{''.join(rows)}</table>"


def _ratio_cell(v) -> str:
    if v is None:
        return "<td>–</td>"
    style = ' style="color:#a00"' if v > 1.0 else ""
    return f"<td{style}>{v:.2f}×</td>"


def equal_cost_table(rows: list[tuple[str, dict]]) -> str:
    """Each band-limited method against the supersampler that costs what it costs: ``rows``
    are (label, a metrics ``equal_cost`` dict); an empty string when nothing was timed."""
    body = []
    for label, entries in rows:
        for m, e in entries.items():
            capped = " (capped)" if e["capped"] else ""
            flip = "–" if e["flip_supersampled"] is None else f"{e['flip_supersampled']:.4f}"
            body.append(f"<tr><th>{html.escape(label)}</th><th>{html.escape(m)}</th>"
                        f"<td>{e['cost']:.2f}</td><td>{e['spp']}{capped}</td>"
                        f"<td>{e['rmse']:.4f}</td><td>{e['rmse_supersampled']:.4f}</td>"
                        f"{_ratio_cell(e['rmse_ratio'])}<td>{e['flip']:.4f}</td><td>{flip}</td>"
                        f"{_ratio_cell(e['flip_ratio'])}</tr>")
    if not body:
        return ""
    return ("<p>At equal cost: a method's kernel time in one-sample shades, and the "
            "supersampler (the baseline's kind) that many samples take in that time, rounded "
            "up. A ratio below 1 means the method beats supersampling at its own cost.</p>"
            "<table><tr><th></th><th>method</th><th>cost (1-spp shades)</th><th>equal-cost spp</th>"
            "<th>RMSE</th><th>RMSE supersampled</th><th>ratio</th><th>FLIP</th>"
            "<th>FLIP supersampled</th><th>ratio</th></tr>" + "".join(body) + "</table>")


def cost_plot(data: dict, title: str, front: list[dict] | None = None) -> str:
    """The supersampler's cost curve with the timed methods on it (``data``: metrics.json)."""
    points = data.get("supersampling", {}).get("points", [])
    if len(points) < 2:
        return ""
    methods = {m: {"cost": e["cost"], "rmse": e["rmse"]}
               for m, e in data.get("equal_cost", {}).items()}
    return img_tag(plots.cost_curve(points, methods, title, front), title, pixelated=False)


def write_report(evals: list[Evaluation], images: dict[str, dict], out: Path, title: str) -> Path:
    """``images``: shader → (view → method → PNG path), as written by write_images."""
    parts = [f"<!doctype html><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{STYLE}</style><h1>{html.escape(title)}</h1>",
             "<p>RMSE over pixels, channels and views against the 2048-sample ground truth "
             "(values clamped to [0, 1]; a NaN or infinite value counts as an error of 1). "
             "Heatmaps show per-pixel error (inferno, 0 to 0.5). "
             "Times are OpenCL kernel times (profiling events, each method's fastest of "
             f"interleaved rounds) on {html.escape(evals[0].device if evals else '')}.</p>",
             summary_table(evals) if evals else ""]
    metrics = [ev.metrics() for ev in evals]
    parts.append(equal_cost_table([(ev.shader, m["equal_cost"]) for ev, m in zip(evals, metrics)]))
    for ev, m in zip(evals, metrics):
        parts.append(f"<h2>{html.escape(ev.shader)}</h2>")
        parts.append(cost_plot(m, f"{ev.shader}: error against cost"))
        parts += [f"<p><b>{html.escape(describe(m, c).removeprefix('warning: '))}</b></p>"
                  for m, c in ev.nonfinite.items()]
        parts += [f"<p><b>{html.escape(describe_loss(m, l).removeprefix('warning: '))}</b></p>"
                  for m, l in ev.contrast_loss.items() if l and m.startswith("bl")]
        for view, paths in images[ev.shader].items():
            figs = []
            for method, path in paths.items():
                errors = None if method.endswith(("_error", "_flip")) else ev.view_errors(method)
                err = "" if errors is None else (
                    f" (RMSE {errors[ev.views.index(_view(ev, view))]:.4f})")
                figs.append(img_link(path, out, f"{view} {method}{err}"))
            parts.append("<div>" + "".join(figs) + "</div>")
    path = out / "index.html"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".html.tmp")
    tmp.write_text("\n".join(parts))
    tmp.replace(path)
    return path


def _view(ev: Evaluation, name: str):
    return next(v for v in ev.views if v.name == name)
