"""Search budgets.  ``paper`` is Dorn et al.'s: population 200, 20 generations,
10 restarts, 100 Nelder–Mead restarts; ``quick`` is for tests and the demo."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Preset:
    population: int
    generations: int
    restarts: int
    fit_restarts: int
    fit_evals: int  # Nelder–Mead evaluations per restart
    tournament: int = 3
    crossover: float = 0.9
    elite: int = 2
    train_stride: int = 2  # the search trains on every train_stride-th pixel in x and y
    # Nelder–Mead restarts explore on every fit_coarse-th training pixel in x and y, then the
    # best is polished on all of them; restarts stop after fit_patience without improvement
    # (one lockstep wave of fit_parallel: at the paper's budget noise1's fits ran four waves
    # after the first restart, 2-3 minutes a genome, and none bettered the first restart's best by
    # the relative 1e-4 that counts, clbl/ga/fit.py)
    fit_coarse: int = 2
    fit_patience: int | None = 8
    # the fit_screen best genomes at dataflow widths are re-ranked by one cheap Nelder–Mead
    # run each before the best three get full fits
    fit_screen: int = 8
    # Nelder–Mead restarts run in lockstep waves of fit_parallel simplices, each round one
    # population launch (clbl/ga/fit.py); 1 runs them one after another
    fit_parallel: int = 8
    # the genetic search scores genomes on every ga_coarse-th training pixel in x and y, and the
    # ga_rescore best distinct genomes are scored again on all of them before screening: where
    # the space is enumerated (circles2's 32,767 genomes at the paper budget) scoring them is
    # most of the search's time
    ga_coarse: int = 1
    ga_rescore: int = 32

    @property
    def budget(self) -> int:
        """Evaluations the GA may spend: below it, enumerate every subset instead."""
        return self.population * self.generations * self.restarts


PRESETS = {
    "paper": Preset(population=200, generations=20, restarts=10, fit_restarts=100, fit_evals=200,
                    ga_coarse=3),
    "quick": Preset(population=24, generations=6, restarts=2, fit_restarts=4, fit_evals=80,
                    train_stride=3, fit_screen=4),
}


def preset(name: str) -> Preset:
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}") from None
