"""Kernel timing from OpenCL profiling events, as the evaluation protocol reports it.

Times are device time (``profile.end - profile.start`` of each event), not wall-clock time, so
Python overhead and queue latency do not blur the comparison between shaders. The figure is the
median of several repeats after discarded warm-up runs (which absorb program build, first-touch
allocation and cache warm-up); results are meant to be compared as ratios within one run on one
device (docs/method.md section 6).

:func:`time_kernels` times several launches *interleaved* (one run of each per round), so a
transient load on the machine (another process, a core's frequency change) slows every method
of a round alike instead of one method's whole block of repeats; the protocol reports each
launch's fastest round, since such interference only ever adds time.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass

import pyopencl as cl

Launch = Callable[[], "cl.Event | Sequence[cl.Event]"]

_NS = 1e-9  # OpenCL profiling counters are in nanoseconds


@dataclass(frozen=True)
class Timing:
    """Device time of one kernel launch (seconds): median and minimum of the repeats."""

    median_s: float
    min_s: float
    samples: tuple[float, ...]

    def ratio_to(self, other: Timing) -> float:
        """How many times slower than ``other`` (median over median); 2.0 means twice the time."""
        if not other.median_s > 0.0:
            raise ValueError(f"cannot take a ratio to a timing with median {other.median_s}")
        return self.median_s / other.median_s


def _events(result) -> list[cl.Event]:
    """Normalise what ``launch()`` returned to a non-empty list of events."""
    events = [result] if isinstance(result, cl.Event) else result
    if not isinstance(events, (list, tuple)) or not all(isinstance(e, cl.Event) for e in events):
        raise TypeError(f"launch() must return a pyopencl.Event or a list of them, got {result!r}")
    if not events:
        raise ValueError("launch() returned no events, so there is nothing to time")
    return list(events)


def _device_seconds(events: list[cl.Event]) -> float:
    cl.wait_for_events(events)
    try:
        return sum((e.profile.end - e.profile.start) * _NS for e in events)
    except cl.Error as exc:
        raise RuntimeError(
            "OpenCL profiling information is unavailable; create the queue with"
            " PROFILING_ENABLE (clbl.device.get_device() does)"
        ) from exc


def _check_count(name: str, value: int, least: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise ValueError(f"{name} must be an integer >= {least}, got {value!r}")


def time_kernel(launch: Launch, warmup: int = 2, repeats: int = 7) -> Timing:
    """Time ``launch()`` (which enqueues work and returns its event or events) on the device.

    Each launch is waited for before the next, so repeats never overlap; a launch of several
    events counts the sum of their device times.
    """
    _check_count("warmup", warmup, 0)
    _check_count("repeats", repeats, 1)
    for _ in range(warmup):
        cl.wait_for_events(_events(launch()))
    samples = tuple(_device_seconds(_events(launch())) for _ in range(repeats))
    return Timing(median_s=statistics.median(samples), min_s=min(samples), samples=samples)


def time_kernels(launches: Mapping[Hashable, Launch], warmup: int = 1, rounds: int = 9
                 ) -> dict[Hashable, Timing]:
    """Time every launch in ``launches`` round-robin: ``warmup`` discarded runs of each, then
    ``rounds`` rounds of one run of each.  Returns a Timing per name (median and minimum over
    the rounds)."""
    _check_count("warmup", warmup, 0)
    _check_count("rounds", rounds, 1)
    for launch in launches.values():
        for _ in range(warmup):
            cl.wait_for_events(_events(launch()))
    samples: dict[Hashable, list[float]] = {name: [] for name in launches}
    for _ in range(rounds):
        for name, launch in launches.items():
            samples[name].append(_device_seconds(_events(launch())))
    return {name: Timing(median_s=statistics.median(v), min_s=min(v), samples=tuple(v))
            for name, v in samples.items()}


def fastest_round(launches: Mapping[Hashable, Launch], rounds: int, warmup: int = 1,
                  repeats: int = 5) -> dict[Hashable, Timing]:
    """Each launch's fastest :func:`time_kernel` (``warmup`` then the median of ``repeats``)
    over ``rounds`` rounds that interleave the launches, so that a busy moment of the machine
    falls on all of them alike (the benches' throughput tables)."""
    _check_count("rounds", rounds, 1)
    best: dict[Hashable, Timing] = {}
    for _ in range(rounds):
        for key, launch in launches.items():
            t = time_kernel(launch, warmup=warmup, repeats=repeats)
            if key not in best or t.median_s < best[key].median_s:
                best[key] = t
    return best
