"""The report of one experiment (``clbl run``): errors (RMSE, FLIP, SSIM) on training and
held-out views, time ratios, the images with error and FLIP heatmaps (linked files beside
the report), and the search's convergence and Pareto plots."""

from __future__ import annotations

import html
from pathlib import Path

from clbl.bandlimit.transform import describe_fallback
from clbl.metrics.bands import describe_loss
from clbl.protocol import baseline_name
from clbl.report import plots
from clbl.report.html import STYLE, cost_plot, equal_cost_table, img_link, img_tag
from clbl.report.outputs import write_text

def _methods(ev) -> tuple[str, ...]:
    """The images shown per view, in order (the baseline named by its sample count; ``hand``:
    a hand-antialiased shader as written, beside clbl's band-limiting of what it smooths)."""
    shown = ["truth", "1spp", ev.baseline, "replace_all", "searched", "bl"]
    same = ev.equal_cost().get("bl")
    if same and baseline_name(same["spp"]) not in shown:  # bl's equal-cost supersampler
        shown.append(baseline_name(same["spp"]))
    return tuple(shown + ["hand", "bl_gl"])


def error_table(data: dict) -> str:
    names = [k for k in data["rmse"]]
    head = "".join(f"<th>{html.escape(n)}</th>" for n in names)
    figures = [("RMSE, training views", data["rmse"]),
               ("RMSE, held-out views", data["rmse_heldout"])]
    # results from before the perceptual metrics have none
    figures += [(label, data[key]) for label, key in (
        ("mean FLIP, training", "flip"), ("mean FLIP, held-out", "flip_heldout"),
        ("SSIM, training", "ssim"), ("SSIM, held-out", "ssim_heldout")) if key in data]
    rows = "".join(
        f"<tr><th>{label}</th>" + "".join(
            f"<td>{values[n]:.4f}</td>" if n in values else "<td>–</td>" for n in names) + "</tr>"
        for label, values in figures)
    ratios = "".join(f"<tr><th>{html.escape(k.replace('_', ' '))}</th><td>{v:.2f}×</td></tr>"
                     for k, v in data["time_ratio"].items())
    return (f"<table><tr><th>error against the ground truth</th>{head}</tr>{rows}</table>"
            f"<table><tr><th>kernel time ratio</th><th></th></tr>{ratios}</table>")


def motion_section(data: dict, motion, out: Path) -> str:
    """Flicker and RMSE per camera path and method, and the animated previews."""
    if not motion:
        return ""
    methods = list(next(iter(motion.values())).flicker)
    head = "".join(f"<th>{html.escape(m)}</th>" for m in methods)
    rows = "".join(
        f"<tr><th>{html.escape(name)} flicker</th>"
        + "".join(f"<td>{m.flicker[k]:.4f}</td>" for k in methods)
        + f"</tr><tr><th>{html.escape(name)} RMSE</th>"
        + "".join(f"<td>{m.evaluation.rmse[k]:.4f}</td>" for k in methods) + "</tr>"
        for name, m in motion.items())
    views = next(iter(motion.values())).evaluation.views
    first = views[0]
    parts = [f"<h2>In motion</h2><p>{len(views)} frames per camera path at {first.width}×{first.height}. flicker = RMS of each "
             "method's frame-to-frame change minus the ground truth's (docs/evaluation.md): 0 "
             "moves exactly as the truth does.</p>",
             f"<table><tr><th>camera path</th>{head}</tr>{rows}</table>"]
    for name in motion:
        preview = out / "motion" / f"{name}.png"
        if preview.exists():
            parts.append(img_link(preview, out, f"{name}: 1 spp, baseline, clbl, truth",
                                  pixelated=False))
    return "".join(parts)


def _scale(data: dict) -> str:
    scale = data.get("texture_scale")
    return "" if scale is None else f" (texture scale {scale:g})"


def write_experiment_report(data: dict, result, out: Path, motion=None) -> Path:
    parts = [f"<!doctype html><meta charset='utf-8'><title>clbl: {html.escape(data['name'])}"
             f"</title><style>{STYLE}</style><h1>{html.escape(data['name'])}</h1>",
             f"<p>{html.escape(data['shader'])}: preset {data['preset']}, seed {data['seed']}, "
             f"kernel {data['kernel']}, on the {data.get('geometry', 'plane')}"
             f"{_scale(data)}; replaced nodes {data['chosen']}. "
             "RMSE against the 2048-sample ground truth; replace_all = every candidate with "
             "dataflow widths, searched = the chosen nodes with dataflow widths, bl = searched "
             f"with fitted widths. Device: {html.escape(data['device'])}.</p>",
             error_table(data),
             equal_cost_table([("training", data.get("equal_cost", {})),
                               ("held-out", data.get("equal_cost_heldout", {}))]),
             cost_plot(data, "error against cost, training views",
                       [p["measured"] for p in result.pareto if "measured" in p])]
    parts += [f"<p class='warn'><b>{html.escape(describe_loss(m, losses, where))}</b></p>"
              for key, where in (("contrast_loss", "training "),
                                 ("contrast_loss_heldout", "held-out "))
              for m, losses in data.get(key, {}).items() if m in ("bl", "searched")]
    fallback = result.stats.get("fallback")
    if fallback:
        what = describe_fallback(fallback.get("rule", "local"), fallback["samples"])
        parts.append(f"<p class='warn'><b>The searched result {html.escape(fallback['reason'])}"
                     f", so clbl returns {html.escape(what)} instead.</b></p>")
    elif result.stats.get("rejected_for_contrast") and not data.get("chosen"):
        parts.append("<p class='warn'><b>Every fitted result lost contrast the fitting "
                     "reference keeps, so clbl returns the shader as it is (no node "
                     "replaced).</b></p>")
    if (out / "viewer.html").exists():
        parts.append("<p><b><a href='viewer.html'>Live viewer</a></b>: the original shader "
                     "(one sample per pixel) and the band-limited one side by side in WebGL2; "
                     "drag to turn and tilt the camera, scroll to move over the plane.</p>")
    mode = result.stats.get("mode")
    if mode == "genetic":
        parts.append(img_tag(plots.convergence(result.log, "genetic search convergence"),
                             "convergence", pixelated=False))
    elif mode == "exhaustive":  # one step: a plot would be a single dot
        parts.append(f"<p>Search: exhaustive, every one of "
                     f"{result.stats.get('distinct_genomes')} distinct genomes scored.</p>")
    if result.pareto:
        parts.append(img_tag(plots.pareto([], result.pareto, "error x cost"), "Pareto front",
                             pixelated=False))
    parts.append(motion_section(data, motion, out))

    for label, ev, folder in (("training", result.training, "training"),
                              ("held-out", result.heldout, "heldout")):
        parts.append(f"<h2>{label} views</h2>")
        shown = _methods(ev)
        for view in ev.views:
            d = out / folder / view.name.replace("/", "_")
            figs = []
            for m in shown:
                path = d / f"{m}.png"
                if path.exists():
                    per_view = ev.view_errors(m)
                    err = f" {per_view[ev.views.index(view)]:.4f}" if per_view else (
                        " (exported GLSL, OpenGL)" if m == "bl_gl" else "")
                    figs.append(img_link(path, out, f"{view.name} {m}{err}"))
            for method, kind in (("bl", "error"), ("bl", "FLIP"), (ev.baseline, "FLIP")):
                heat = d / f"{method}_{kind.lower()}.png"
                if heat.exists():
                    flip = ev.perceptual.get(method) if kind == "FLIP" else None
                    note = f" {flip['flip'][ev.views.index(view)]:.4f}" if flip else ""
                    figs.append(img_link(heat, out, f"{view.name} {method} {kind}{note}"))
            parts.append("<div>" + "".join(figs) + "</div>")
    path = out / "index.html"
    write_text(path, "\n".join(parts))
    return path
