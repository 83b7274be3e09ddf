"""The genetic search loop, shaped like DEAP without its globals: per
generation select → vary → evaluate only genomes not seen before (fitness is
cached by genome) → record.  When every subset fits in the budget the space is
enumerated instead.  Deterministic for a seed: every restart draws from its
own ``numpy.random.Generator`` seeded by (seed, restart)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from clbl.ga import operators as op
from clbl.ga.presets import Preset

Evaluate = Callable[[list[op.Genome]], np.ndarray]


@dataclass
class SearchState:
    fitness: dict[op.Genome, float] = field(default_factory=dict)
    log: list[dict] = field(default_factory=list)
    interrupted: bool = False

    @property
    def best(self) -> tuple[op.Genome, float]:
        genome = min(self.fitness, key=lambda g: (self.fitness[g], g))
        return genome, self.fitness[genome]


def _evaluate_new(genomes, evaluate: Evaluate, state: SearchState) -> int:
    new = sorted({g for g in genomes if g not in state.fitness})
    if new:
        for g, e in zip(new, evaluate(new)):
            state.fitness[g] = float(e) if np.isfinite(e) else 1e3
    return len(new)


def _record(state, record, **entry):
    genome, error = state.best
    entry |= {"best_error": error, "best_genome": "".join("1" if b else "0" for b in genome),
              "distinct_evaluated": len(state.fitness)}
    state.log.append(entry)
    if record:
        record(entry)


def _next_generation(pop, state, preset: Preset, rng, n):
    children = op.elite(pop, state.fitness, preset.elite)
    while len(children) < preset.population:
        a = op.tournament(pop, state.fitness, preset.tournament, rng)
        b = op.tournament(pop, state.fitness, preset.tournament, rng)
        if rng.random() < preset.crossover:
            a, b = op.uniform_crossover(a, b, rng)
        children += [op.mutate(a, 1.0 / n, rng), op.mutate(b, 1.0 / n, rng)]
    return children[: preset.population]


def genetic_search(n: int, evaluate: Evaluate, preset: Preset, seed: int,
                   record: Callable[[dict], None] | None = None, space=None) -> SearchState:
    """Search genomes of ``n`` bits for the lowest ``evaluate`` error.  ``space`` is (how many
    distinct genomes there are, a function listing them), by default every subset; when it
    fits the budget the space is enumerated."""
    state = SearchState()
    count, every = space or (2 ** n, lambda: op.all_genomes(n))
    try:
        if count <= preset.budget:
            genomes = every()
            new = _evaluate_new(genomes, evaluate, state)
            _record(state, record, mode="exhaustive", restart=0, generation=0, evaluated=new)
            return state
        for restart in range(preset.restarts):
            rng = np.random.default_rng([seed, restart])
            pop = [op.random_genome(n, rng) for _ in range(preset.population)]
            for generation in range(preset.generations):
                new = _evaluate_new(pop, evaluate, state)
                errors = [state.fitness[g] for g in pop]
                _record(state, record, mode="genetic", restart=restart, generation=generation,
                        evaluated=new, population_mean=float(np.mean(errors)))
                pop = _next_generation(pop, state, preset, rng, n)
    except KeyboardInterrupt:
        state.interrupted = True  # keep what was found; the caller finishes cleanly
    return state
