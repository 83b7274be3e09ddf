"""Nelder–Mead fitting (nlopt ``LN_NELDERMEAD``) of the linear width
coefficients of one genome, with random restarts, bounds, and a finite penalty
for non-finite errors (a NaN objective silently derails nlopt).  The best point
seen is tracked here, since a forced stop loses nlopt's own."""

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


def fit_widths(objective, x0: np.ndarray, free: np.ndarray, restarts: int, max_evals: int,
               seed: int) -> FitResult:
    """Minimize ``objective(x)`` over the coordinates ``free`` of x, starting at x0."""
    x0 = np.asarray(x0, np.float64)
    if not free.size:
        e = float(objective(x0))
        return FitResult(x0, e, e, 1)
    best = {"x": x0.copy(), "e": float(objective(x0)), "n": 1}
    start_error = best["e"]
    scale = np.maximum(np.abs(x0[free]), 0.05)
    lower, upper = np.zeros(free.size), np.maximum(8 * scale, 1.0)

    def f(v, grad):
        x = x0.copy()
        x[free] = v
        e = float(objective(x))
        e = e if np.isfinite(e) else PENALTY
        best["n"] += 1
        if e < best["e"]:
            best["x"], best["e"] = x, e
        return e

    rng = np.random.default_rng(seed)
    interrupted = False
    try:
        for r in range(restarts):
            start = x0[free] if r == 0 else np.clip(
                best["x"][free] * np.exp(rng.normal(0, 0.5, free.size)), lower, upper)
            opt = nlopt.opt(nlopt.LN_NELDERMEAD, free.size)
            opt.set_lower_bounds(lower)
            opt.set_upper_bounds(upper)
            opt.set_initial_step(0.25 * scale)
            opt.set_maxeval(max_evals)
            opt.set_xtol_rel(1e-4)
            opt.set_min_objective(f)
            try:
                opt.optimize(np.clip(start, lower, upper))
            except (nlopt.RoundoffLimited, ValueError):
                pass  # the tracked best stands
    except KeyboardInterrupt:
        interrupted = True
    return FitResult(best["x"], best["e"], start_error, best["n"], interrupted)
