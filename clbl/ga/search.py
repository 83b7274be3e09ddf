"""A whole search: fitting reference → genetic search over node subsets →
Nelder–Mead on the widths of the best subsets → the final specialized shader,
scored against the ground truth on the training *and* held-out views with
kernel times measured in the same run.

Progress shows generation, best error and evaluations per second; a JSON-lines
log gets one deterministic line per generation (no timings, so the same seed
gives the same log); Ctrl-C stops the search and keeps the best found so far
(see :func:`run_search`).
"""

from __future__ import annotations

import contextlib
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from clbl.bandlimit.cost import shader_cost
from clbl.bandlimit.local import can_sample
from clbl.bandlimit.widths import DEFAULT_MODEL_CHOICE, DEFAULT_SEARCH
from clbl.library.spec import DEFAULT_KERNEL
from clbl.bandlimit import lattice
from clbl.bandlimit.transform import (OF_RESULT, Transformed, bandlimit, can_split,
                                      describe_fallback, fallback_shader, live_sites,
                                      sampled_sites, specialize)
from clbl.ga.algorithm import SearchState, genetic_search
from clbl.ga.fit import FitResult, fit_widths
from clbl.ga.operators import Genome
from clbl.ga.population import PopulationEvaluator
from clbl.ga.presets import Preset
from clbl.ir import nodes as N
from clbl.interrupt import checkpoint
from clbl.metrics import rmse
from clbl.metrics.timing import time_kernels
from clbl.protocol import Evaluation, Protocol, baseline_name, evaluate
from clbl.render import ShaderProgram
from clbl.scene import view_set

FIT_TOP = 3  # genomes whose widths are fitted
#: the point counts a search's fallback to the local sampling rule tries, fewest first
#: (_Search._sample_count); beside them, where the shader draws a lattice, the same counts faded
#: to its mean and the cell rule (clbl.bandlimit.lattice), and where the result replaced nodes,
#: the same counts splitting the footprint between points and its closed forms (local.split).
#: 12 and 16 are tried only where nothing cheaper reaches the aim: edges inside cells (Voronoi,
#: hexagons, discs) are sampled, not blurred, so in the near field 8 points lose to 16
#: samples, and the faded far field does not make it up (1.07–1.30x the 16-spp error at 8
#: points, 0.73–0.89x at 16: docs/method.md §4.6)
FALLBACK_SAMPLES = (2, 4, 6, 8, 12, 16)
#: the scales of the footprint under which the faded rule's far field is taken, tried at each
#: count: how soon a pattern's cells average to its mean differs from shader to shader (a
#: Truchet's arcs sooner than Voronoi cells), and the fitting reference picks (docs/method.md
#: §4.6)
FADE_SCALES = (1.0, 2.0, 4.0, 8.0)
#: the share by which two close candidates' errors (fitting errors, or the truth errors they
#: estimate: _estimate) differ by the fitting reference's noise alone: less is a tie
NOISE_MARGIN = 0.03
#: a scale above 1 fades sooner, which is more shrinkage towards the mean (and what can lose
#: contrast the truth keeps): it is taken only where it scores this share better than the same
#: points at scale 1, more than the noise between close candidates
FADE_MARGIN = NOISE_MARGIN
#: a fallback costs several one-sample shades, so it replaces a searched result that still
#: stands (one that kept the pattern) only where its fitting error is lower by this share: a
#: tie within the fitting reference's noise keeps the cheaper closed form
FALLBACK_MARGIN = 0.05
#: the share of the baseline's error against the ground truth that a result aims at: one whose
#: fitting error estimates more than this (:func:`_short`) is offered the fallbacks, and a
#: fallback reaching it ends their search.  At 1.0 a result that only ties the baseline on the
#: noisy fitting reference passes, and comes out at about 1.0x the 16-spp error on the truth
#: (the Truchet's closed form: 1.02x, where the faded points score 0.87x)
AIM = 0.8

#: a fit of one genome: (its fitting error, the genome, the fit)
Fit = tuple[float, Genome, FitResult]


@dataclass
class SearchResult:
    """What a search found.  After Ctrl-C (``interrupted``) some of it may be missing:
    ``genome``/``final_root`` are None when no genome was evaluated yet, ``training`` and
    ``heldout`` when the final evaluation did not finish."""

    genome: tuple[bool, ...] | None
    chosen: list[int]
    coefficients: dict[int, list[float]]
    train_error: dict[str, float]  # against the fitting reference
    training: Evaluation | None
    heldout: Evaluation | None
    final_root: object
    log: list[dict]
    stats: dict = field(default_factory=dict)
    pareto: list[dict] = field(default_factory=list)
    interrupted: bool = False
    interrupted_in: list[str] = field(default_factory=list)  # the phases Ctrl-C stopped
    # k where the result is the whole shader by the local sampling rule (the search's
    # fallback, stats["fallback"] says why); then no node is chosen
    local_samples: int | None = None
    # the fallback's rule ("local"; "faded" or "cells": clbl.bandlimit.lattice), None where none
    fallback_rule: str | None = None
    # the chosen nodes that take the local sampling rule (site -> its points; search.widths
    # with "local")
    sampled: dict[int, int] = field(default_factory=dict)
    # the faded rule's scale of the footprint its far field is taken under (FADE_SCALES),
    # None unless the fallback is that rule
    fade_scale: float | None = None


def _cost(ev: PopulationEvaluator, genome, kernel) -> float:
    """Modelled device cost of the genome's band-limited shader at its start widths (a
    moments width costs its mean–variance chain), in multiply-adds, from the per-call costs
    bench/primitives.py measured (clbl.bandlimit.cost)."""
    shader = specialize(ev.root, ev.replaced(genome), ev.sw, ev.start(genome), kernel)
    return round(shader_cost(shader.root), 1)


def _pareto(points: list[dict]) -> list[dict]:
    front, best = [], float("inf")
    for p in sorted(points, key=lambda p: (p["cost"], p["error"])):
        if p["error"] < best:
            front.append(p)
            best = p["error"]
    return front


def _rule(choice) -> tuple[str, int | None, float]:
    """(rule, points, fade scale) of a fallback choice: a local sampling rule's k, "faded K"
    or "faded K xC" (the local rule faded to the mean beyond the lattice's window, under the
    footprint scaled by C), "split K" (the searched result at K points carrying part of the
    footprint), or "cells"."""
    if choice == "cells":
        return "cells", None, 1.0
    if isinstance(choice, str):
        rule, k, *scale = choice.split()
        return rule, int(k), float(scale[0][1:]) if scale else 1.0
    return "local", choice, 1.0


def _faded(k: int, fade: float) -> str:
    return f"faded {k}" if fade == 1.0 else f"faded {k} x{fade:g}"


def _shrinks_for_nothing(choice, errors: dict) -> bool:
    """Whether ``choice`` is the faded rule at a scale above 1 that scores no better than
    FADE_MARGIN below the same points at scale 1 (scored before it, in ``errors``)."""
    rule, k, fade = _rule(choice)
    if rule != "faded" or fade == 1.0 or k is None:
        return False
    plain = errors.get(_faded(k, 1.0))
    return plain is not None and errors[choice] > plain * (1.0 - FADE_MARGIN)


def _short(error: float, target: float) -> bool:
    """Whether a fitting ``error`` estimates a ground-truth error above AIM times the
    baseline's, ``target`` being the baseline's own fitting error (the twin reference's).
    Each error is an RMS over octaves of MSEs against a reference of 16 samples, so with
    independent sampling noise the squared fitting error is the squared truth error plus the
    reference's noise, and the twin's is twice that noise:

        error² ≈ e² + target²/2,   e16² ≈ target²/2,   so e / e16 ≈ √(2 error² / target² − 1)

    and e ≤ AIM · e16 is error ≤ target · √((1 + AIM²) / 2), that is :func:`_estimate`'s
    e ≤ AIM · target/√2."""
    return _estimate(error, target) > AIM * target * math.sqrt(0.5)


def _estimate(error: float, target: float) -> float:
    """The truth error a fitting ``error`` estimates (:func:`_short`'s model: error² ≈ e² +
    target²/2, ``target`` the baseline's own fitting error), 0 where the error is within the
    reference's noise."""
    return math.sqrt(max(error * error - 0.5 * target * target, 0.0))


def _pays(fallback: float, result: float) -> bool:
    """Whether a fallback's error (a fitting error, or an RMSE against the ground truth) is
    FALLBACK_MARGIN below the result's: it costs several one-sample shades, so a tie keeps the
    closed forms."""
    return fallback < result * (1.0 - FALLBACK_MARGIN)


def _ends_early(choice, error: float, target: float) -> bool:
    """Whether a faithful fallback ``choice`` scoring ``error`` is taken before the costlier
    ones are tried: it reaches the aim (not :func:`_short` of ``target``), and it is not the
    faded rule at a scale above 1.
    Against a noisy fitting reference a smooth mean scores as well as the truth, so a wider
    fade's error flatters it most; it competes on the best score alone."""
    rule, _, fade = _rule(choice)
    return not _short(error, target) and not (rule == "faded" and fade != 1.0)


def _bits(genome) -> str:
    return "".join("1" if b else "0" for b in genome)


def run_search(shader, preset: Preset, seed: int = 0, kernel: str = DEFAULT_KERNEL,
               objectives=("error",), log_path: Path | None = None, show_progress: bool = True,
               protocol: Protocol = Protocol(), size: int = 256, train_views=None,
               heldout_views=None, widths=DEFAULT_SEARCH, compared=None,
               width_choice: str = DEFAULT_MODEL_CHOICE) -> SearchResult:
    """Search, fit and evaluate; views default to the ``paper`` and ``heldout`` sets.
    ``widths``: the width models the search may give each replaced node (widths.SEARCHABLE;
    with more than one, genes per node choose, or one gene for the whole shader where
    ``width_choice`` is "shader": clbl.ga.population, docs/moments.md).
    ``compared``: other programs of the shader the final evaluation scores beside the result
    (the shader as written, where it antialiases by hand: clbl.shader.Shader.hand_removed).

    Ctrl-C in the genetic search, screening or fitting keeps the best found so far (checked,
    as every result is, not to lose the pattern at the fitting resolution) and returns it
    without its final evaluation, which at full size and truth takes from seconds to minutes;
    Ctrl-C anywhere else returns at once too.  Either way the result says ``interrupted``."""
    run = _Search(shader, preset, seed, kernel, objectives, protocol,
                  list(train_views or view_set("paper", size, size)),
                  list(heldout_views or view_set("heldout", size, size)), tuple(widths),
                  width_choice)
    run.compared = dict(compared or {})
    return run.run(log_path, show_progress)


class _Search:
    """One search's steps and what they found so far, so that Ctrl-C in any step
    leaves the rest known."""

    # Steps of the search proper; after Ctrl-C in one of them the rest are skipped and the
    # best so far is chosen (_choose), not evaluated.  A Ctrl-C in any other step ends the run.
    SEARCHING = ("ga", "screen", "fit")

    def __init__(self, shader, preset, seed, kernel, objectives, protocol, train, heldout,
                 widths=DEFAULT_SEARCH, width_choice: str = DEFAULT_MODEL_CHOICE) -> None:
        self.shader, self.preset, self.seed, self.kernel = shader, preset, seed, kernel
        self.widths, self.width_choice = widths, width_choice
        self.objectives, self.protocol, self.train, self.heldout_views = (
            objectives, protocol, train, heldout)
        self.t0 = time.perf_counter()
        # filled in by the steps: ev (_reference), state (_ga), fit and final (_choose), training
        # and heldout (_evaluate)
        self.ev: PopulationEvaluator | None = None
        self.state: SearchState | None = None
        self.fit: Fit | None = None
        self.final: Transformed | None = None
        self.training: Evaluation | None = None
        self.heldout: Evaluation | None = None
        self.ranked: list[Genome] = []
        self.screened: dict[Genome, float] = {}
        self.fits: list[Fit] = []
        self.pareto: list[dict] = []
        self.stopped: list[str] = []
        self.times: dict[str, float] = {}
        self.rejected: list[dict] = []  # fits refused for losing contrast (_faithful)
        self.compared: dict = {}  # programs scored beside the result (run_search)
        # the local sampling rule in place of a result that must not be returned (_evaluate)
        self.fallback: dict | None = None
        # the fallback rules not taken because they lost the pattern (choice -> its losses)
        self.fallback_losses: dict[str, list] = {}
        # a fallback the final evaluation tried and undid (_evaluate)
        self.declined: dict | None = None
        # the last fallback ladder's (target, result it split, its choice and errors): the
        # final evaluation asks again for the one _sample_if_short declined
        self._ladder: tuple | None = None

    # ---- what an earlier step found, for the steps that run only after it

    @property
    def _evaluator(self) -> PopulationEvaluator:
        if self.ev is None:
            raise RuntimeError("the search has no evaluator yet: its reference step has not run")
        return self.ev

    @property
    def _ga_state(self) -> SearchState:
        if self.state is None:
            raise RuntimeError("the search has no genetic search state yet: its ga step has not "
                               "run")
        return self.state

    @property
    def _best_fit(self) -> Fit:
        if self.fit is None:
            raise RuntimeError("the search has chosen no fit yet: its _choose step has not run")
        return self.fit

    def run(self, log_path, show_progress: bool) -> SearchResult:
        self.show_progress = show_progress
        steps = [("reference", self._reference), ("ga", lambda: self._ga(log_path, show_progress)),
                 ("screen", self._screen), ("fit", self._fit), ("evaluate", self._choose),
                 ("evaluate", self._evaluate), ("evaluate", self._pareto)]
        for phase, step in steps:
            if self.stopped and (phase in self.SEARCHING or step != self._choose):
                continue
            started = time.perf_counter()
            try:
                done = step()
            except KeyboardInterrupt:
                done = False
            self.times[phase] = self.times.get(phase, 0.0) + time.perf_counter() - started
            if not done:
                self.stopped.append(phase)
                if phase not in self.SEARCHING:
                    break
        return self._result()

    # ---- the steps: each returns False when Ctrl-C cut it short (or raises it); their
    # checkpoints (clbl.interrupt) sit where a step has done some of its work

    def _reference(self) -> bool:
        checkpoint("reference")
        self.ev = PopulationEvaluator(self.shader, self.train, self.kernel,
                                      self.protocol.bl_settings, self.protocol.spp_baseline,
                                      self.preset.train_stride, self.widths, self.width_choice)
        return True

    def _ga(self, log_path, show_progress: bool) -> bool:
        ev, shader, preset = self._evaluator, self.shader, self.preset
        coarse = ev.thinned(preset.ga_coarse)
        progress = Progress(TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(),
                            disable=not show_progress, transient=True)
        count, _ = space = ev.space()
        total = 1 if count <= preset.budget else preset.restarts * preset.generations
        task = progress.add_task(f"search {shader.name}", total=total)
        started = time.perf_counter()
        with contextlib.ExitStack() as stack:
            log_file = stack.enter_context(open(log_path, "w")) if log_path else None

            def record(entry):
                if log_file:
                    log_file.write(json.dumps(entry) + "\n")
                    log_file.flush()
                rate = ev.evaluations / max(time.perf_counter() - started, 1e-9)
                progress.update(task, advance=1, description=(
                    f"{shader.name} restart {entry['restart']} gen {entry['generation']} "
                    f"best {entry['best_error']:.4f} ({rate:.0f} evals/s)"))
                checkpoint("ga")

            with progress:
                state = self.state = genetic_search(ev.genome_length, coarse.genome_errors,
                                                    preset, self.seed, record, space)
        self.ranked = self._rescored(state)[:max(preset.fit_screen, FIT_TOP)]
        return not state.interrupted

    def _rescored(self, state: SearchState) -> list:
        """The searched genomes, distinct, best first: where the genetic search scored them on
        coarse pixels (Preset.ga_coarse), the ga_rescore best of them in the order of their
        errors on every training pixel (ev.scores), the rest after them."""
        ev = self._evaluator
        ranked = self._distinct(sorted(state.fitness, key=lambda g: (state.fitness[g], sum(g), g)))
        if self.preset.ga_coarse <= 1 or state.interrupted:
            return ranked
        head, tail = ranked[:self.preset.ga_rescore], ranked[self.preset.ga_rescore:]
        full = dict(zip(head, ev.genome_errors(head)))
        return sorted(head, key=lambda g: (full[g], sum(g), g)) + tail

    def _distinct(self, genomes: list) -> list:
        """The genomes that give distinct shaders, in order: bits of sites subsumed by a
        replaced piecewise subprogram change nothing, and three genomes of one shader took
        three of the four screening places (circles1 spelled saturate(sign(...)))."""
        seen, out = set(), []
        for g in genomes:
            models = self._evaluator.models(g)
            key = tuple((s, models[s]) for s in live_sites(self.shader.root, list(models)))
            if key not in seen:
                seen.add(key)
                out.append(g)
        return out

    def _screen(self) -> bool:
        """Re-rank the best genomes at their start widths by a cheap fit: one Nelder–Mead run
        on the thinned pixels each.  A genome whose start widths are poor can fit well
        (noise2: pnoise with the colour-ramp smoothsteps ranks 4th unfitted, 1st fitted), so
        the full fits go to the best after screening."""
        ev, genomes = self._evaluator, self.ranked
        if len(genomes) <= FIT_TOP:
            return True
        thin = ev.thinned(self.preset.fit_coarse)
        for i, genome in enumerate(genomes):
            x0 = ev.start(genome)
            coarse = lambda x, g=genome: thin.errors([ev.row(g, x)])[0]  # noqa: E731
            fit = fit_widths(coarse, x0, ev.free(genome), 1,
                             self.preset.fit_evals, self.seed + 1000 + i,
                             bounds=ev.bounds(genome, x0))
            if fit.interrupted:
                return False  # a partial screening ranks nothing: keep the unfitted order
            self.screened[genome] = fit.error
            checkpoint("screen")
        self.ranked = sorted(genomes, key=lambda g: (self.screened[g], g))
        return True

    def _fit(self) -> bool:
        ev, preset = self._evaluator, self.preset
        thin = ev.thinned(preset.fit_coarse)
        for i, genome in enumerate(self.ranked[:FIT_TOP]):
            x0 = ev.start(genome)
            free = ev.free(genome)
            objective = lambda x, g=genome: ev.errors([ev.row(g, x)])[0]  # noqa: E731
            coarse = lambda x, g=genome: thin.errors([ev.row(g, x)])[0]  # noqa: E731
            # the restarts' simplices share population launches (fit.py, lockstep waves)
            rows = lambda X, g=genome: thin.errors([ev.row(g, x) for x in X])  # noqa: E731
            fit = fit_widths(objective, x0, free, preset.fit_restarts, preset.fit_evals,
                             self.seed + i, coarse if thin is not ev else None,
                             preset.fit_patience, rows=rows, parallel=preset.fit_parallel,
                             bounds=ev.bounds(genome, x0))
            self.fits.append((fit.error, genome, fit))
            if fit.interrupted:
                return False
            checkpoint("fit")
        return True

    def _choose(self) -> bool:
        """The best fit (or, with none, the best genome at its start widths) as a shader."""
        state = self.state
        if state is None or not state.fitness:
            return True  # stopped before the first genome was scored: nothing to evaluate
        ev = self._evaluator
        if self.stopped and self.show_progress:
            print("interrupted: keeping the best found so far, not evaluated", file=sys.stderr,
                  flush=True)
        self.ranked = self.ranked or self._distinct(
            sorted(state.fitness, key=lambda g: (state.fitness[g], sum(g), g)))
        if not self.fits:
            genome = self.ranked[0]
            x0 = ev.start(genome)
            # (on every training pixel where the genetic search's coarse pixels were rescored)
            e = ev.scores.get(ev.canonical(genome), state.fitness[genome])
            self.fits.append((e, genome, FitResult(x0, e, e, 0, True)))
        fit = self.fit = self._faithful(self._cheapest_ties(self.fits))
        self.final = specialize(self.shader.root, ev.replaced(fit[1]), ev.sw,
                                fit[2].coefficients, self.kernel)
        self._sample_if_short()
        return True

    def _cheapest_ties(self, fits: list[Fit]) -> list[Fit]:
        """The fits in the order they are offered (_faithful takes the first that keeps the
        pattern): the best by error with the fits that replace the same nodes under other
        width models and whose estimated truth error (_estimate) is within NOISE_MARGIN of
        its, cheapest first by modelled cost (_cost), then the rest by error.  A costlier
        width model whose fit scores 0.5% better is a tie, and it cost 18 one-sample shades
        where the dataflow widths of the same node cost 11 (a graph paper's step lines).
        Fits of other node sets are not reordered: where the reference's noise dwarfs the
        truth error, which set wins is the fitting reference's call alone (on a zig-zag at
        32², fits 0.1% apart on it estimate 4% apart and were 22% apart on the truth, and
        reordering them by cost made equal spellings search apart)."""
        ev = self._evaluator
        ranked = sorted(fits, key=lambda t: (t[0], t[1]))
        target = ev.sixteen_error()
        nodes = ev.replaced(ranked[0][1])
        best = _estimate(ranked[0][0], target)
        near = [f for f in ranked if ev.replaced(f[1]) == nodes
                and _estimate(f[0], target) <= best * (1.0 + NOISE_MARGIN)]
        cost = {f[1]: _cost(ev, f[1], self.kernel) for f in near}
        near.sort(key=lambda f: (cost[f[1]], f[0], f[1]))
        offered = {id(f) for f in near}
        return near + [f for f in ranked if id(f) not in offered]

    def _sample_if_short(self) -> None:
        """Replace the result by the whole shader under a fallback rule where it falls short:
        every fit lost the pattern (_faithful), or its fitting error estimates a truth error
        above AIM times the baseline's (_short of PopulationEvaluator.sixteen_error, the
        fitting reference's own supersampler).  The rule is the cheapest of _sample_count's
        that reaches the aim, else the best of them if it beats the result by FALLBACK_MARGIN;
        otherwise the result stays."""
        if not self._can_fall_back():
            return
        fit = self._best_fit
        lost = bool(self.rejected) and not any(fit[1])
        error, target = float(fit[0]), self._evaluator.sixteen_error()
        if not lost and not _short(error, target):
            return
        choice, errors = self._sample_count(target)
        if choice is None or not lost and not _pays(errors[choice], error):
            return
        reason = ("lost the pattern where the shader shows it" if lost else
                  f"falls short of {AIM:g}x its own supersampler's error on the fitting "
                  f"reference (fitting error {error:.4f}, the supersampler's {target:.4f})")
        self._fall_back(reason, choice, {"fitting_error": error, "sampled_errors": errors,
                                         "target": target})

    def _fall_back(self, reason: str, choice, figures: dict) -> None:
        rule, k, fade = _rule(choice)
        if "sampled_errors" in figures:  # (keys: each local k, "faded K [xC]" or "cells")
            figures["sampled_errors"] = {str(c): e for c, e in figures["sampled_errors"].items()}
        self.fallback = {"reason": reason, "rule": rule, "samples": k, "replaced": {
            "chosen": self._chosen(), **figures}, "lost_the_pattern": self.fallback_losses}
        if rule == "faded":
            self.fallback["fade"] = fade
        if self.show_progress:
            print(f"the searched result {reason}: it is replaced by "
                  f"{describe_fallback(rule, k, fade)}", file=sys.stderr, flush=True)
        assert self.final is not None, "a fallback replaces a result"
        self.final = fallback_shader(self.shader.root, rule, k, self.kernel,
                                     result=self.final.root, fade=fade)

    def _faithful(self, fits: list[Fit]) -> Fit:
        """The best fit that loses the pattern in no footprint octave where the fitting
        reference shows it (clbl.metrics.bands.contrast_losses): keeping less than half its
        contrast there while further from the reference than the shader itself at one sample
        is; if every fit does, the shader itself (no node replaced).  A result that loses the
        pattern where the shader would have shown it is never returned; one that is greyer than
        the truth where the shader aliases (a far field a footprint without its correlation
        blurs early) is returned, and every evaluation flags it."""
        ev = self._evaluator
        self.rejected = []
        none = tuple(False for _ in range(ev.genome_length))
        x0 = ev.start(none)
        itself = ev.row(none, x0)
        for fit in fits:
            losses = ev.contrast_losses(ev.row(fit[1], fit[2].coefficients), against=itself)
            if not losses:
                return fit
            self.rejected.append({"genome": _bits(fit[1]), "error": fit[0], "losses": losses})
        e = float(ev.errors([itself])[0])
        if self.show_progress:
            print("every fitted result lost the pattern where the shader itself shows it: no "
                  "node is replaced" + ("" if can_sample(self.shader.root) else
                                        " (the shader is returned as it is)"),
                  file=sys.stderr, flush=True)
        return e, none, FitResult(x0, e, e, 0, False)

    def _evaluate(self) -> bool:
        if self.final is None:
            return True
        checkpoint("evaluate")
        root, kernel, chosen = self.shader.root, self.kernel, self._chosen()
        variants = {
            "replace_all": ShaderProgram(bandlimit(root, "all", kernel).root),
            "searched": ShaderProgram(bandlimit(root, chosen, kernel).root),
            "bl": ShaderProgram(self.final.root),
        } | self.compared
        self.training = evaluate(self.shader, self.train, self.protocol, variants=variants)
        self.heldout = evaluate(self.shader, self.heldout_views, self.protocol,
                                variants=variants)
        floor = None if self.fallback else self._dishonest()
        reason = floor or (None if self.fallback else self._behind_baseline())
        choice = None
        if reason and self._can_fall_back():
            choice, errors = self._sample_count(self._evaluator.sixteen_error())
        if reason is not None and choice is not None:
            before = self.final, self.training, self.heldout
            self._fall_back(reason, choice, {"rmse": self.training.rmse["bl"],
                                             "sampled_errors": errors,
                                             "rmse_heldout": self.heldout.rmse["bl"]})
            variants["bl"] = ShaderProgram(self.final.root)
            try:  # (both view sets, or neither: Ctrl-C keeps the result as it was evaluated)
                # (the replacement alone is rendered: the ground truth and the other
                # methods' images are those just made)
                training = evaluate(self.shader, self.train, self.protocol, variants=variants,
                                    reuse=before[1], changed=frozenset({"bl"}))
                heldout = evaluate(self.shader, self.heldout_views, self.protocol,
                                   variants=variants, reuse=before[2],
                                   changed=frozenset({"bl"}))
            except KeyboardInterrupt:
                self._undo(before)
                raise
            if floor is None and not _pays(training.rmse["bl"], before[1].rmse["bl"]):
                # (a fallback that does not pay on the training views: fallback_declined)
                assert self.fallback is not None, "set by _fall_back"
                self.declined = self.fallback | {"rmse_fallback": training.rmse["bl"]}
                self._undo(before)
                if self.show_progress:
                    print("the fallback was no nearer the ground truth on the training views: "
                          "the searched result stays", file=sys.stderr, flush=True)
            else:
                self.training, self.heldout = training, heldout
        return True

    def _undo(self, before) -> None:
        """The result and its evaluations back, as they were before a fallback replaced them."""
        self.final, self.training, self.heldout = before
        self.fallback = None

    def _behind_baseline(self) -> str | None:
        """Why the result is offered the fallbacks once more on the final evaluation, if it is:
        its RMSE against the ground truth on the training views (the views it was fitted on;
        the held-out ones are never consulted) exceeds the baseline supersampler's.  The
        fitting error's estimate (_short) missed it: the fit can lean on the fitting
        reference's own noise."""
        return self._further_than(baseline_name(self.protocol.spp_baseline),
                                  {"training": self.training})

    def _can_fall_back(self) -> bool:
        """Whether a fallback rule takes the shader: it reads no per-pixel input but uv (the
        local rule), or it draws a lattice in a part that does not (the cell rule)."""
        return can_sample(self.shader.root) or bool(lattice.sites(self.shader.root))

    def _dishonest(self) -> str | None:
        """Why the result must not be returned, if it must not (the floor under
        _sample_if_short, on the final evaluation): it is further from the ground truth than
        the shader at one sample on the training or the held-out views."""
        return self._further_than("1spp", {"training": self.training,
                                           "held-out": self.heldout})

    @staticmethod
    def _further_than(method: str, evaluations: dict) -> str | None:
        """Why bl is further from the ground truth than ``method`` on the first of the
        labelled ``evaluations`` where it is, or None."""
        for label, ev in evaluations.items():
            assert ev is not None, "called by _evaluate once the view sets are scored"
            if ev.rmse["bl"] > ev.rmse[method]:
                return (f"is further from the ground truth than {method} on the {label} views "
                        f"(RMSE {ev.rmse['bl']:.4f} against {ev.rmse[method]:.4f})")
        return None

    def _sample_count(self, target: float) -> tuple[int | str | None, dict]:
        """:meth:`_ladder_of` the result, remembered: a result the fitting reference found
        short and no fallback paid for is offered them again where the ground truth finds it
        behind the baseline, and the same ladder on the same reference scores the same (it
        compiled its thirty-odd programs twice)."""
        result = self.final.root if self.final is not None else None
        if self._ladder is not None and self._ladder[0] == target and self._ladder[1] is result:
            return self._ladder[2]
        found = self._ladder_of(target)
        self._ladder = (target, result, found)
        return found

    def _ladder_of(self, target: float) -> tuple[int | str | None, dict]:
        """The fallback for the whole shader, and the fitting error of each one tried: the
        local sampling rule at each of FALLBACK_SAMPLES points and, where the shader draws a
        lattice, the cell rule (``"cells"``) and the local rule faded to the shader's mean
        beyond the lattice's window (``"faded K"``) and, where the result replaced nodes, the
        result split between K points and its closed forms (``"split K"``), in order of their
        evaluations of the shader (a split's scaled by what the result costs beside the
        shader, clbl.bandlimit.cost); the first that reaches the aim against ``target``
        (_ends_early), else the one that scores best, of those that keep the pattern (None if
        none does)."""
        root = self.shader.root
        tried: list[tuple[int | str, float]] = [(k, k) for k in FALLBACK_SAMPLES
                                                ] if can_sample(root) else []
        found = lattice.sites(root)
        if found:
            tried.append(("cells", max(lattice.evaluations(len(a)) for _, a in found)))
            if can_sample(root) and lattice.measured_mean(root) is not None:
                tried += [(_faded(k, c), k) for k in FALLBACK_SAMPLES for c in FADE_SCALES]
        result = self.final.root if self.final is not None and self._chosen() else None
        if result is not None and can_split(result):  # (so the shader samples too)
            # (a split that would cost more than the fitting reference's supersampler is not
            # offered: that supersampler is the baseline it has to beat at its cost)
            ratio = max(1.0, shader_cost(result) / max(shader_cost(root), 1e-9))
            tried += [(f"split {k}", k * ratio) for k in FALLBACK_SAMPLES
                      if k * ratio <= self._evaluator.spp_fit]
        # (at equal evaluations: the cell rule, then the faded points, then the plain ones)
        tried.sort(key=lambda t: (t[1], 0 if t[0] == "cells" else 1 if isinstance(t[0], str)
                                  else 2))
        ev = self._evaluator
        errors, faithful = {}, []
        none = tuple(False for _ in range(ev.genome_length))
        itself = ev.row(none, ev.start(none))
        faded: dict[int, dict[float, tuple]] = {}  # k -> fade scale -> scores
        for choice, _ in tried:
            checkpoint("evaluate")
            rule, k, fade = _rule(choice)
            # a rule that averages to a mean (faded, cells) may lose the pattern where the
            # fitting reference keeps it: such a rule is not taken (the plain points are an
            # average of the shader itself, and lose nothing but by their noise)
            if rule == "faded":
                assert k is not None, "the faded rule takes a number of points"
                if k not in faded:  # (every scale at once: one kernel, its scale a parameter)
                    program = fallback_shader(root, rule, k, self.kernel, fade=N.Param(0)).root
                    faded[k] = dict(zip(FADE_SCALES, ev.program_rows_scores(
                        program, [[c] for c in FADE_SCALES], itself)))
                errors[choice], losses = faded[k][fade]
            else:
                errors[choice], losses = ev.program_scores(
                    fallback_shader(root, rule, k, self.kernel, result=result).root,
                    itself if rule != "local" else None)
            if losses:
                self.fallback_losses[str(choice)] = losses
                continue
            if _shrinks_for_nothing(choice, errors):
                continue
            faithful.append(choice)
            if _ends_early(choice, errors[choice], target):
                return choice, errors
        return (min(faithful, key=lambda c: errors[c]) if faithful else None), errors

    def _pareto(self) -> bool:
        if "cost" in self.objectives and self.final is not None:
            ev = self._evaluator  # (a final shader: _choose ran, after _reference and _ga)
            scored = {ev.canonical(g): e for g, e in self._ga_state.fitness.items()}
            front = _pareto([{"genome": _bits(g), "error": e, "cost": _cost(ev, g, self.kernel)}
                             for g, e in scored.items()])
            self.pareto = self._measured(front, scored)
        return True

    def _measured(self, front: list[dict], genomes) -> list[dict]:
        """The front with each genome's shader (at its start widths, as its ``cost`` was
        modelled) rendered on the training views and timed against the shader at one sample in
        the same rounds: ``measured`` = its cost in one-sample shades and RMSE against the
        ground truth, the axes of the supersampler's cost curve (Evaluation.supersampled)."""
        if self.training is None:
            return front
        ev, truth = self._evaluator, self.training.images["truth"]
        by_bits = {_bits(g): g for g in genomes}
        one = ShaderProgram(self.shader.root).launch_1spp(self.train, self.protocol.settings)
        launches = {}
        for p in front:
            g = by_bits[p["genome"]]
            shader = specialize(ev.root, ev.replaced(g), ev.sw, ev.start(g), self.kernel)
            launches[p["genome"]] = ShaderProgram(shader.root).launch_1spp(
                self.train, self.protocol.bl_settings)
            checkpoint("evaluate")
        timed = time_kernels({"": one[0]} | {k: launch for k, (launch, _) in launches.items()},
                             warmup=1, rounds=self.protocol.timing_rounds)
        for p in front:
            launch, read = launches[p["genome"]]
            p["measured"] = {"cost": timed[p["genome"]].min_s / timed[""].min_s,
                             "rmse": rmse(read(launch()), truth)}
        return front

    # ---- the result

    def _chosen(self) -> list[int]:
        """The genome's replaced sites that show in the shader (a site inside a chosen
        piecewise subprogram is subsumed by it: its bit does nothing)."""
        return live_sites(self.shader.root, list(self._evaluator.models(self._best_fit[1])))

    def _result(self) -> SearchResult:
        ev, state = self.ev, self.state
        wall = time.perf_counter() - self.t0
        ga_s = self.times.get("ga", 0.0)
        fit_s = self.times.get("screen", 0.0) + self.times.get("fit", 0.0)
        stats = {"wall_s": wall, "ga_s": ga_s, "fit_s": fit_s,
                 # where the wall time went: reference (16-spp fitting reference and the
                 # program's build), ga, screen, fit, evaluate (ground truth, baselines,
                 # timing rounds on training and held-out views)
                 "phase_s": dict(self.times)}
        if ev is not None:
            stats |= {"device_s": ev.device_s, "compile_s": ev.compile_s,
                      "compile_share": ev.compile_s / wall, "evaluations": ev.evaluations,
                      "evaluations_per_s": ev.evaluations / max(ga_s + fit_s, 1e-9),
                      "candidates": ev.size, "train_pixels_per_view": int(ev.pixels.size)}
        if state is not None:
            stats |= {"widths": list(self.widths), "width_choice": self.width_choice,
                      # each replaced node's width model (the genome's model bits)
                      # (a search state: _reference ran before _ga)
                      "width_models": {str(s): m for s, m
                                       in self._evaluator.models(self.fit[1]).items()
                                       if s in self._chosen()} if self.fit is not None else None,
                      "distinct_genomes": len(state.fitness),
                      # fits refused because they lost contrast the fitting reference keeps
                      "rejected_for_contrast": self.rejected,
                      # why the result was replaced by the local sampling rule, at how many
                      # points, and what it replaced (None: it was not)
                      "fallback": self.fallback,
                      # a fallback tried on the final evaluation and undone (_keep), or None
                      "fallback_declined": self.declined,
                      "mode": state.log[0]["mode"] if state.log else "none",
                      "screened": {_bits(g): e for g, e in self.screened.items()}}
        if self.final is None:  # nothing to show but how far it got
            return SearchResult(None, [], {}, {}, None, None, None, state.log if state else [],
                                stats, [], True, self.stopped)
        # a final shader: _choose ran, so every step before it did
        ev, state = self._evaluator, self._ga_state
        error, genome, fit = self._best_fit
        coefficients = {}
        # (a fallback of the shader itself replaces the result; a split keeps it inside)
        kept = not self.fallback or self.fallback["rule"] in OF_RESULT
        chosen = self._chosen() if kept else []
        for s in chosen:
            base = ev.sw.slots[s]
            block = fit.coefficients[base: base + ev.sw.sizes[s]]
            coefficients[s] = [float(v) for v in block]
        train_error = {"searched": state.fitness.get(genome, error), "fitted": error,
                       "start_of_fit": fit.start_error}
        sampled = sampled_sites(ev.replaced(genome), ev.sw, fit.coefficients) if kept else {}
        return SearchResult(genome, chosen, coefficients, train_error, self.training,
                            self.heldout, self.final.root, state.log, stats, self.pareto,
                            bool(self.stopped), self.stopped,
                            self.fallback["samples"] if self.fallback else None,
                            self.fallback["rule"] if self.fallback else None, sampled,
                            self.fallback.get("fade") if self.fallback else None)
