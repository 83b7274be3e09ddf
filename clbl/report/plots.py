"""Plots for reports (matplotlib, Agg backend), returned as PNG bytes."""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def convergence(log: list[dict], title: str) -> bytes:
    """Best training error per generation, one line per restart."""
    fig, ax = plt.subplots(figsize=(5, 3.2))
    restarts = sorted({e["restart"] for e in log})
    for r in restarts:
        pts = [(e["generation"], e["best_error"]) for e in log if e["restart"] == r]
        if len(pts) == 1:
            ax.plot(*zip(*pts), "o", label=f"restart {r}")
        else:
            ax.plot(*zip(*pts), marker=".", label=f"restart {r}")
    ax.set_xlabel("generation")
    ax.set_ylabel("best RMSE vs fitting reference")
    ax.set_title(title)
    if 1 < len(restarts) <= 10:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _png(fig)


def pareto(points: list[dict], front: list[dict], title: str) -> bytes:
    """Error against cost of the evaluated genomes, with the Pareto front."""
    fig, ax = plt.subplots(figsize=(5, 3.2))
    if points:
        ax.scatter([p["cost"] for p in points], [p["error"] for p in points], s=8, alpha=0.4,
                   label="evaluated")
    ax.plot([p["cost"] for p in front], [p["error"] for p in front], "r.-", label="Pareto front")
    ax.set_xlabel("cost (operations)")
    ax.set_ylabel("RMSE vs fitting reference")
    ax.set_title(title)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _png(fig)


def ratios(rows: list[dict], title: str) -> bytes:
    """Ours vs the paper: L2 ratio against the supersampled baseline per shader."""
    fig, ax = plt.subplots(figsize=(6, 3.2))
    names = [r["shader"] for r in rows]
    x = range(len(rows))
    ax.bar([i - 0.2 for i in x], [r["ratio_ours"] for r in rows], 0.4, label="clbl")
    ax.bar([i + 0.2 for i in x], [r["ratio_paper"] or 0 for r in rows], 0.4, label="paper")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(list(x), names, rotation=30)
    ax.set_ylabel("L2 / L2 of baseline")
    ax.set_title(title)
    ax.legend(fontsize=7)
    return _png(fig)


def cost_curve(supersampling: list[dict], methods: dict[str, dict], title: str,
               front: list[dict] | None = None) -> bytes:
    """RMSE against cost in one-sample shades (log-log): the supersampler at each of its
    sample counts (a line, each point labelled), each band-limited method as a marker, and
    the search's Pareto front where it was measured the same way.  A method below the line
    is a better use of its time than supersampling."""
    fig, ax = plt.subplots(figsize=(5, 3.4))
    pts = sorted(supersampling, key=lambda p: p["spp"])
    ax.plot([p["cost"] for p in pts], [p["rmse"] for p in pts], "k.-", label="supersampling")
    for p in pts:
        ax.annotate(f"{p['spp']}", (p["cost"], p["rmse"]), textcoords="offset points",
                    xytext=(3, 3), fontsize=7)
    if front:
        ax.plot([p["cost"] for p in front], [p["rmse"] for p in front], "r.--", alpha=0.6,
                label="search's Pareto front")
    for (name, m), marker in zip(methods.items(), "o^sDvP*X"):
        ax.plot([m["cost"]], [m["rmse"]], marker, label=name)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cost (one-sample shades, measured)")
    ax.set_ylabel("RMSE vs ground truth")
    ax.set_title(title)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    return _png(fig)
