"""A whole search: fitting reference → genetic search over node subsets →
Nelder–Mead on the widths of the best subsets → the final specialized shader,
scored against the ground truth on the training *and* held-out views with
kernel times measured in the same run.

Progress shows generation, best error and evaluations per second; a JSON-lines
log gets one deterministic line per generation (no timings, so the same seed
gives the same log); Ctrl-C stops the search and keeps the best found so far.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from clbl.bandlimit.transform import bandlimit, specialize
from clbl.codegen.opencl import shade_function
from clbl.ga.algorithm import genetic_search
from clbl.ga.fit import FitResult, fit_widths
from clbl.ga.population import PopulationEvaluator
from clbl.ga.presets import Preset
from clbl.protocol import Evaluation, Protocol, evaluate
from clbl.render import ShaderProgram
from clbl.scene import view_set

FIT_TOP = 3  # genomes whose widths are fitted


@dataclass
class SearchResult:
    genome: tuple[bool, ...]
    chosen: list[int]
    coefficients: dict[int, list[float]]
    train_error: dict[str, float]  # against the fitting reference
    training: Evaluation
    heldout: Evaluation
    final_root: object
    log: list[dict]
    stats: dict = field(default_factory=dict)
    pareto: list[dict] = field(default_factory=list)
    interrupted: bool = False


def _cost(root, genome, sites, kernel) -> int:
    """Operation-count cost model: temporaries of the lowered band-limited shader."""
    chosen = [s for s, b in zip(sites, genome) if b]
    return shade_function(bandlimit(root, chosen, kernel).root).count("const lanef")


def _pareto(points: list[dict]) -> list[dict]:
    front, best = [], float("inf")
    for p in sorted(points, key=lambda p: (p["cost"], p["error"])):
        if p["error"] < best:
            front.append(p)
            best = p["error"]
    return front


def run_search(shader, preset: Preset, seed: int = 0, kernel: str = "tent",
               objectives=("error",), log_path: Path | None = None, show_progress: bool = True,
               protocol: Protocol = Protocol(), size: int = 256, train_views=None,
               heldout_views=None) -> SearchResult:
    """Search, fit and evaluate; views default to the ``paper`` and ``heldout`` sets."""
    t0 = time.perf_counter()
    train = list(train_views or view_set("paper", size, size))
    heldout_views = list(heldout_views or view_set("heldout", size, size))
    ev = PopulationEvaluator(shader, train, kernel, protocol.bl_settings, protocol.spp_baseline,
                             preset.train_stride)
    n = ev.size
    log_file = open(log_path, "w") if log_path else None
    progress = Progress(TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(),
                        disable=not show_progress, transient=True)
    total = 1 if 2 ** n <= preset.budget else preset.restarts * preset.generations
    task = progress.add_task(f"search {shader.name}", total=total)
    started = time.perf_counter()

    def record(entry):
        if log_file:
            log_file.write(json.dumps(entry) + "\n")
            log_file.flush()
        rate = ev.evaluations / max(time.perf_counter() - started, 1e-9)
        progress.update(task, advance=1, description=(
            f"{shader.name} restart {entry['restart']} gen {entry['generation']} "
            f"best {entry['best_error']:.4f} ({rate:.0f} evals/s)"))

    with progress:
        state = genetic_search(n, ev.genome_errors, preset, seed, record)
    if log_file:
        log_file.close()
    ga_s = time.perf_counter() - started

    thin = ev.thinned(preset.fit_coarse)
    interrupted = state.interrupted
    ranked = sorted(state.fitness, key=lambda g: (state.fitness[g], g))
    ranked, screen = _screen(ev, thin, ranked[:max(preset.fit_screen, FIT_TOP)], shader.root,
                             preset, seed, interrupted)
    fits = []
    for i, genome in enumerate(ranked[:FIT_TOP]):
        if interrupted:
            break
        x0 = np.array(ev.default_coefficients, np.float64)
        free = _free(ev, genome, shader.root)
        objective = lambda x, g=genome: ev.errors([ev.sw.params(g, x[n:])])[0]  # noqa: E731
        coarse = lambda x, g=genome: thin.errors([ev.sw.params(g, x[n:])])[0]  # noqa: E731
        fit = fit_widths(objective, x0, free, preset.fit_restarts, preset.fit_evals, seed + i,
                         coarse if thin is not ev else None, preset.fit_patience)
        fits.append((fit.error, genome, fit))
        interrupted = fit.interrupted
    fit_s = time.perf_counter() - started - ga_s
    if not fits:  # interrupted before fitting: the best genome with dataflow widths
        genome = ranked[0]
        x0 = np.array(ev.default_coefficients, np.float64)
        e = state.fitness[genome]
        fits.append((e, genome, FitResult(x0, e, e, 0, True)))
    error, genome, fit = min(fits, key=lambda t: (t[0], t[1]))
    final = specialize(shader.root, genome, ev.sw, fit.coefficients, kernel)
    chosen = [s for s, b in zip(ev.sw.sites, genome) if b]
    coefficients = {}
    for s in chosen:
        base = ev.sw.slots[s]
        block = fit.coefficients[base: base + ev.sw.sizes[s]]
        coefficients[s] = [float(v) for v in block]
    variants = {
        "replace_all": ShaderProgram(bandlimit(shader.root, "all", kernel).root),
        "searched": ShaderProgram(bandlimit(shader.root, chosen, kernel).root),
        "bl": ShaderProgram(final.root),
    }
    training = evaluate(shader, train, protocol, variants=variants)
    heldout = evaluate(shader, heldout_views, protocol, variants=variants)
    pareto = []
    if "cost" in objectives:
        pareto = _pareto([{"genome": "".join("1" if b else "0" for b in g), "error": e,
                           "cost": _cost(shader.root, g, ev.sw.sites, kernel)}
                          for g, e in state.fitness.items()])
    wall = time.perf_counter() - t0
    stats = {"wall_s": wall, "ga_s": ga_s, "fit_s": fit_s, "compile_s": ev.compile_s,
             "compile_share": ev.compile_s / wall, "evaluations": ev.evaluations,
             "evaluations_per_s": ev.evaluations / max(ga_s + fit_s, 1e-9),
             "distinct_genomes": len(state.fitness), "candidates": n,
             "mode": state.log[0]["mode"] if state.log else "none",
             "screened": {"".join("1" if b else "0" for b in g): e for g, e in screen.items()},
             "train_pixels_per_view": int(ev.pixels.size)}
    return SearchResult(genome, chosen, coefficients,
                        {"searched": state.fitness[genome], "fitted": error,
                         "start_of_fit": fit.start_error},
                        training, heldout, final.root, state.log, stats, pareto, interrupted)


def _screen(ev, thin, genomes, root, preset: Preset, seed: int, interrupted: bool):
    """Re-rank ``genomes`` (ranked by their error at the dataflow widths) by a cheap fit: one
    Nelder–Mead run on the thinned pixels each.  A genome whose dataflow widths are poor can
    fit well (noise2: pnoise with the colour-ramp smoothsteps ranks 4th unfitted, 1st fitted),
    so the full fits go to the best after screening.  Returns (genomes, screened errors)."""
    if interrupted or len(genomes) <= FIT_TOP:
        return genomes, {}
    n = ev.size
    screened = {}
    try:
        for i, genome in enumerate(genomes):
            x0 = np.array(ev.default_coefficients, np.float64)
            coarse = lambda x, g=genome: thin.errors([ev.sw.params(g, x[n:])])[0]  # noqa: E731
            screened[genome] = fit_widths(coarse, x0, _free(ev, genome, root), 1,
                                          preset.fit_evals, seed + 1000 + i).error
    except KeyboardInterrupt:
        return genomes, screened
    return sorted(genomes, key=lambda g: (screened[g], g)), screened


def _free(ev: PopulationEvaluator, genome, root) -> np.ndarray:
    """Indices of the coefficients that matter for ``genome`` (its replaced nodes)."""
    idx = []
    for site, bit in zip(ev.sw.sites, genome):
        if bit:
            base = ev.sw.slots[site]
            idx += range(base, base + ev.sw.sizes[site])
    return np.array(idx, dtype=int)
