"""Genetic operators: small pure functions of immutable genomes and an explicit
``numpy.random.Generator``.  A genome is a tuple of bools, one per candidate
node (True: band-limited)."""

from __future__ import annotations

import numpy as np

Genome = tuple[bool, ...]


def random_genome(n: int, rng: np.random.Generator) -> Genome:
    return tuple(bool(b) for b in rng.random(n) < 0.5)


def tournament(population: list[Genome], fitness: dict[Genome, float], k: int,
               rng: np.random.Generator) -> Genome:
    """The fittest (lowest error) of k individuals drawn with replacement."""
    picks = rng.integers(0, len(population), size=k)
    return min((population[i] for i in picks), key=lambda g: fitness[g])


def uniform_crossover(a: Genome, b: Genome, rng: np.random.Generator) -> tuple[Genome, Genome]:
    """Each bit from either parent with probability ½; the second child takes the rest."""
    take = rng.random(len(a)) < 0.5
    return (tuple(x if t else y for x, y, t in zip(a, b, take)),
            tuple(y if t else x for x, y, t in zip(a, b, take)))


def mutate(genome: Genome, rate: float, rng: np.random.Generator) -> Genome:
    """Flip each bit with probability ``rate``."""
    flips = rng.random(len(genome)) < rate
    return tuple(bit != f for bit, f in zip(genome, flips))


def elite(population: list[Genome], fitness: dict[Genome, float], count: int) -> list[Genome]:
    """The ``count`` best distinct genomes (ties broken by the genome, for determinism)."""
    return sorted(set(population), key=lambda g: (fitness[g], g))[:count]


def all_genomes(n: int) -> list[Genome]:
    """Every subset, for exhaustive search when 2^n fits the budget."""
    return [tuple(bool(i >> k & 1) for k in range(n)) for i in range(2 ** n)]
