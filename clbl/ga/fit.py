"""Nelder–Mead fitting (nlopt ``LN_NELDERMEAD``) of the linear width
coefficients of one genome, with random restarts, bounds, and a finite penalty
for non-finite errors (a NaN objective silently derails nlopt).  The best point
seen is tracked here, since a forced stop loses nlopt's own.

Coarse to fine: the restarts may explore a cheaper objective (the training
pixels thinned out), after which one Nelder–Mead run polishes the best point
on the full objective, whose value is the one reported.  Restarts stop early
once ``patience`` of them in a row have not improved the best by a relative
1e-4: the restart count is a budget, not a quota."""

from __future__ import annotations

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

    def __init__(self, objective, x0: np.ndarray, free: np.ndarray):
        self.objective, self.x0, self.free = objective, x0, free
        self.x, self.e, self.n = x0.copy(), np.inf, 0
        self(x0[free])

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


def fit_widths(objective, x0: np.ndarray, free: np.ndarray, restarts: int, max_evals: int,
               seed: int, coarse=None, patience: int | None = None) -> FitResult:
    """Minimize ``objective(x)`` over the coordinates ``free`` of x, starting at x0;
    ``coarse`` (optional) is a cheaper objective for the restarts."""
    x0 = np.asarray(x0, np.float64)
    if not free.size:
        e = float(objective(x0))
        return FitResult(x0, e, e, 1)
    fine = _Tracked(objective, x0, free)
    start_error = fine.e
    explore = fine if coarse is None else _Tracked(coarse, x0, free)
    scale = np.maximum(np.abs(x0[free]), 0.05)
    lower, upper = np.zeros(free.size), np.maximum(8 * scale, 1.0)
    rng = np.random.default_rng(seed)
    interrupted, stale = False, 0
    try:
        for r in range(restarts):
            start = x0[free] if r == 0 else np.clip(
                explore.x[free] * np.exp(rng.normal(0, 0.5, free.size)), lower, upper)
            before = explore.e
            _nelder_mead(explore, start, lower, upper, 0.25 * scale, max_evals)
            stale = 0 if explore.e < before * (1 - 1e-4) else stale + 1
            if patience is not None and stale >= patience:
                break
        if explore is not fine:  # polish the coarse optimum on the full objective
            fine(explore.x[free])
            _nelder_mead(fine, explore.x[free], lower, upper, 0.1 * scale, max_evals)
    except KeyboardInterrupt:
        interrupted = True
    evaluations = fine.n + (explore.n if explore is not fine else 0)
    return FitResult(fine.x, fine.e, start_error, evaluations, interrupted)
