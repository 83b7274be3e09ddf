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
    for ev in evals:
        parts.append(f"<h2>{html.escape(ev.shader)}</h2>")
        parts += [f"<p><b>{html.escape(describe(m, c).removeprefix('warning: '))}</b></p>"
                  for m, c in ev.nonfinite.items()]
        parts += [f"<p><b>{html.escape(describe_loss(m, l).removeprefix('warning: '))}</b></p>"
                  for m, l in ev.contrast_loss.items() if l and m.startswith("bl")]
        for view, paths in images[ev.shader].items():
            figs = []
            for method, path in paths.items():
                err = "" if method == "truth" or method.endswith(("_error", "_flip")) else (
                    f" (RMSE {ev.rmse_per_view[method][ev.views.index(_view(ev, view))]:.4f})")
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
