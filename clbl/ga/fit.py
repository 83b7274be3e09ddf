"""Nelder–Mead fitting (nlopt ``LN_NELDERMEAD``) of the linear width
coefficients of one genome, with random restarts, bounds, and a finite penalty
for non-finite errors (a NaN objective silently derails nlopt).  The best point
seen is tracked here, since a forced stop loses nlopt's own.

Coarse to fine: the restarts may explore a cheaper objective (the training
pixels thinned out), after which one Nelder–Mead run polishes the best point
on the full objective, whose value is the one reported.  Restarts stop early
once ``patience`` of them in a row have not improved the best by a relative
1e-4: the restart count is a budget, not a quota.

Batched restarts: given the exploring objective as a function of many points at once
(``rows``) and ``parallel`` > 1, the restarts run in waves of ``parallel`` Nelder–Mead
instances in lockstep (:class:`_Lockstep`): each instance is nlopt's own, in a thread of its
own, and every round gathers each live instance's next point into one call of ``rows`` -- one
population launch for all the simplices.  The first restart runs alone from x0; each later
wave's starts are drawn from the best point before it, so the result depends on ``parallel``
but not on thread timing."""

from __future__ import annotations

import threading
from dataclasses import dataclass

import nlopt
import numpy as np

PENALTY = 1e3


@dataclass
class FitResult:
    coefficients: np.ndarray
    error: float
    start_error: float
    evaluations: int
    interrupted: bool = False


class _Tracked:
    """``objective`` over the free coordinates, with the best point seen and a count."""

    def __init__(self, objective, x0: np.ndarray, free: np.ndarray, evaluate_x0: bool = True):
        self.objective, self.x0, self.free = objective, x0, free
        self.x, self.e, self.n = x0.copy(), np.inf, 0
        if evaluate_x0:
            self(x0[free])

    def absorb(self, other: "_Tracked") -> None:
        """Take ``other``'s best if it is better, and count its evaluations."""
        self.n += other.n
        if other.e < self.e:
            self.x, self.e = other.x, other.e

    def __call__(self, v, grad=None) -> float:
        x = self.x0.copy()
        x[self.free] = v
        e = float(self.objective(x))
        e = e if np.isfinite(e) else PENALTY
        self.n += 1
        if e < self.e:
            self.x, self.e = x, e
        return e


def _nelder_mead(f: _Tracked, start, lower, upper, step, max_evals: int) -> None:
    opt = nlopt.opt(nlopt.LN_NELDERMEAD, f.free.size)
    opt.set_lower_bounds(lower)
    opt.set_upper_bounds(upper)
    opt.set_initial_step(step)
    opt.set_maxeval(max_evals)
    opt.set_xtol_rel(1e-4)
    opt.set_min_objective(f)
    try:
        opt.optimize(np.clip(start, lower, upper))
    except (nlopt.RoundoffLimited, ValueError):
        pass  # the tracked best stands


class _Stop(Exception):
    """Raised in a lockstep instance when the wave is abandoned (Ctrl-C, a failed launch)."""


class _Lockstep:
    """Several nlopt Nelder–Mead instances, each in its own thread, whose objective requests
    are gathered and evaluated together by ``rows`` in the calling thread (which also gets any
    Ctrl-C, since Python delivers signals to the main thread)."""

    def __init__(self, rows):
        self.rows = rows
        self.cv = threading.Condition()
        self.pending: dict[int, np.ndarray] = {}
        self.results: dict[int, float] = {}
        self.live = 0
        self.stop = False

    def request(self, i: int, x: np.ndarray) -> float:
        with self.cv:
            if self.stop:
                raise _Stop
            self.pending[i] = x
            self.cv.notify_all()
            while i not in self.results and not self.stop:
                self.cv.wait()
            if i not in self.results:
                raise _Stop
            return self.results.pop(i)

    def _worker(self, run) -> None:
        try:
            run()
        except _Stop:
            pass
        finally:
            with self.cv:
                self.live -= 1
                self.cv.notify_all()

    def run(self, jobs) -> int:
        """Run every job (a callable making requests) to completion; returns the launches."""
        self.live, launches = len(jobs), 0
        threads = [threading.Thread(target=self._worker, args=(job,), daemon=True) for job in jobs]
        for t in threads:
            t.start()
        try:
            while True:
                with self.cv:
                    while self.live and len(self.pending) < self.live:
                        self.cv.wait(0.05)  # a timeout, so that Ctrl-C gets through
                    if not self.live:
                        break
                    batch = sorted(self.pending.items())
                    self.pending.clear()
                values = self.rows(np.array([x for _, x in batch]))
                launches += 1
                with self.cv:
                    self.results.update({i: float(v) for (i, _), v in zip(batch, values)})
                    self.cv.notify_all()
        except BaseException:
            with self.cv:
                self.stop = True
                self.cv.notify_all()
            for t in threads:
                t.join()
            raise
        for t in threads:
            t.join()
        return launches


def _wave(rows, explore: "_Tracked", starts, lower, upper, step, max_evals: int) -> list:
    """One wave of Nelder–Mead instances from ``starts`` in lockstep; returns each one's best
    error.  Their best points go into ``explore`` even when the wave is interrupted."""
    gate = _Lockstep(rows)
    trackers = []
    for i in range(len(starts)):
        request = lambda x, i=i: gate.request(i, x)  # noqa: E731
        trackers.append(_Tracked(request, explore.x0, explore.free, evaluate_x0=False))
    try:
        gate.run([lambda t=t, x=x: _nelder_mead(t, x, lower, upper, step, max_evals)
                  for t, x in zip(trackers, starts)])
    finally:
        for t in trackers:
            explore.absorb(t)
    return [t.e for t in trackers]


def fit_widths(objective, x0: np.ndarray, free: np.ndarray, restarts: int, max_evals: int,
               seed: int, coarse=None, patience: int | None = None, rows=None,
               parallel: int = 1, bounds=None) -> FitResult:
    """Minimize ``objective(x)`` over the coordinates ``free`` of x, starting at x0, within
    ``bounds`` (lower, upper arrays over ``free``; default 0 to 8 times each start);
    ``coarse`` (optional) is a cheaper objective for the restarts.  ``rows`` (optional) is
    the exploring objective (``coarse`` if given, else ``objective``) of a 2-D array of points,
    one per row: with it and ``parallel`` > 1 the restarts run in lockstep waves."""
    x0 = np.asarray(x0, np.float64)
    if bounds is None:
        lower = np.zeros(free.size)
        upper = np.maximum(8 * np.maximum(np.abs(x0[free]), 0.05), 1.0)
    else:
        lower, upper = (np.asarray(b, np.float64) for b in bounds)
    keep = upper > lower  # a term bounded to one value (an estimate of 0) is not fitted
    free, lower, upper = free[keep], lower[keep], upper[keep]
    x0 = x0.copy()
    x0[free] = np.clip(x0[free], lower, upper)
    if not free.size:
        e = float(objective(x0))
        return FitResult(x0, e, e, 1)
    fine = _Tracked(objective, x0, free)
    start_error = fine.e
    explore = fine if coarse is None else _Tracked(coarse, x0, free)
    scale = np.maximum(np.abs(x0[free]), 0.05 * upper if bounds is not None else 0.05)
    rng = np.random.default_rng(seed)
    interrupted, stale = False, 0
    wave = parallel if rows is not None and parallel > 1 else 1
    try:
        r = 0
        while r < restarts:
            # the first restart alone from x0, as sequentially: the waves after it perturb
            # the fitted optimum, not the start
            k = 1 if r == 0 else min(wave, restarts - r)
            starts = [x0[free] if r + j == 0 else np.clip(
                explore.x[free] * np.exp(rng.normal(0, 0.5, free.size)), lower, upper)
                for j in range(k)]
            before = explore.e
            if k == 1:
                _nelder_mead(explore, starts[0], lower, upper, 0.25 * scale, max_evals)
                results = [explore.e]
            else:
                results = _wave(rows, explore, starts, lower, upper, 0.25 * scale, max_evals)
            r += k
            # patience counts restarts in order, each against the best before its wave
            best, done = before, False
            for e in results:
                stale = 0 if e < best * (1 - 1e-4) else stale + 1
                best = min(best, e)
                if patience is not None and stale >= patience:
                    done = True
            if done:
                break
        if explore is not fine:  # polish the coarse optimum on the full objective
            fine(explore.x[free])
            _nelder_mead(fine, explore.x[free], lower, upper, 0.1 * scale, max_evals)
    except KeyboardInterrupt:
        interrupted = True
    evaluations = fine.n + (explore.n if explore is not fine else 0)
    return FitResult(fine.x, fine.e, start_error, evaluations, interrupted)
