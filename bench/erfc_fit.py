"""Fit the polynomial of the lane erfc in clbl/kernels/lanemath.cl and print its error.

    python bench/erfc_fit.py [--degree 9]

erfc(y) = exp(-y²) Q(y) for y >= 0, where Q(y) = exp(y²) erfc(y) (the scaled complementary
error function) is smooth: 1 at 0, about 1/(y√π) far out.  In t = 1 / (1 + y/2), which maps
[0, ∞) onto (0, 1] (the variable of Numerical Recipes' erfcc), Q(y) = t R(t) with R analytic
and slowly varying, so a polynomial R of low degree gives erfc to a small *relative* error for
every y (far tails included, which the pnoise ramps' recurrences need).  R is fitted on
t ∈ [T_MIN, 1] (y ≤ 10.5: beyond, exp(-y²) is below float32's normal range) by iteratively
reweighted least squares on Chebyshev nodes, minimising the relative error (weights grow where
the error peaks, which drives the fit towards equal ripple).  The device then needs one
division and the exp(-y²) that a Gaussian ramp needs anyway for the density
(docs/primitives.md, "erfc on lanes").

Prints the coefficients (highest degree first, for Horner's rule in C) and the maximum
absolute and relative error of erfc in float64 and with float32 evaluation (the relative error
in float32 is bounded by the rounding of y², about y² 6e-8, not by the fit).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

_erfc = np.vectorize(math.erfc, otypes=[np.float64])


T_MIN = 0.16


def _q(y):
    return _erfc(y) * np.exp(y * y)


def fit(degree: int, iterations: int = 40) -> np.ndarray:
    """Power-basis coefficients (lowest first) of R(t) = Q(y(t)) / t on [T_MIN, 1]."""
    t = T_MIN + (1.0 - np.cos(np.linspace(0.0, math.pi, 8000))) / 2 * (1.0 - T_MIN)
    r = _q(2.0 * (1.0 - t) / t) / t
    weights = 1.0 / r
    poly = np.polynomial.Chebyshev.fit(t, r, degree, domain=[T_MIN, 1.0], w=weights)
    for _ in range(iterations):
        err = np.abs(poly(t) / r - 1.0)
        weights = weights * (1.0 + 30.0 * err / err.max())
        poly = np.polynomial.Chebyshev.fit(t, r, degree, domain=[T_MIN, 1.0], w=weights)
    return poly.convert(kind=np.polynomial.Polynomial).coef


def erfc32(coef: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The device formula in float32: reflection, t, Horner, one exp."""
    x = x.astype(np.float32)
    y = np.abs(x)
    t = (np.float32(1.0) / (np.float32(1.0) + np.float32(0.5) * y)).astype(np.float32)
    c = coef.astype(np.float32)
    r = np.full_like(y, c[-1])
    for k in c[-2::-1]:
        r = (r * t + k).astype(np.float32)
    v = (np.exp(-(y * y)).astype(np.float32) * (t * r)).astype(np.float32)
    return np.where(x < 0, np.float32(2.0) - v, v)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--degree", type=int, default=9)
    args = ap.parse_args(argv)
    coef = fit(args.degree)
    x = np.linspace(-9.0, 9.0, 400001)
    ref = _erfc(x)
    y = np.abs(x)
    t = 1.0 / (1.0 + 0.5 * y)
    v64 = np.exp(-y * y) * t * np.polynomial.Polynomial(coef)(t)
    v64 = np.where(x < 0, 2.0 - v64, v64)
    v32 = erfc32(coef, x).astype(np.float64)
    tail = x > 0
    for name, v in (("float64", v64), ("float32", v32)):
        print(f"degree {args.degree} {name}: max |error| {np.abs(v - ref).max():.2e}, relative "
              f"(x in [0, 4]) {np.abs(v / ref - 1)[tail & (x <= 4)].max():.2e}, "
              f"(x in [0, 9]) {np.abs(v / ref - 1)[tail].max():.2e}")
    print("coefficients, highest degree first:")
    for c in coef[::-1]:
        print(f"    {c:.9e}f")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
