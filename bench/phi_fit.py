"""Fit the polynomial of the normal CDF alone, Φ(z) without its density (clbl/library/common.py,
``clbl_cdf``), and print its error.

    python bench/phi_fit.py [--degree 12] [--clip 5]

A Gaussian-blurred step needs Φ(z) and nothing else.  Through erfc it costs an exp and a
division (the lane form) or two exps (the other targets) where the density is not wanted.
Φ(z) − ½ is odd, so on z clamped to [−c, c] it is z·R(t) with t = 2z²/c² − 1 in [−1, 1] and R
a polynomial: no exp, no division, and odd by construction.  Beyond c = 5, Φ is within
2.9e-7 of 0 or 1, and the device gives 0 and 1 exactly there (two selects).  R is fitted by iteratively reweighted least squares on the absolute
error over z in [0, c] (the weights grow where the error peaks, towards equal ripple).  In
the power basis of t the coefficients stay below 0.2, so Horner's rule in float32 adds
rounding of about 1e-7.

Prints the coefficients (highest degree first, for Horner's rule) and the largest absolute
error of Φ in float64 and with float32 evaluation over z in [−9, 9], clamping included.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

_erfc = np.vectorize(math.erfc, otypes=[np.float64])


def cdf(z):
    return 0.5 * _erfc(-np.asarray(z, np.float64) / math.sqrt(2.0))


def fit(degree: int, clip: float, iterations: int = 60) -> np.ndarray:
    """Power-basis coefficients (lowest first) of R(t), Φ(z) = ½ + z R(2z²/c² − 1)."""
    z = clip * (1.0 - np.cos(np.linspace(0.0, math.pi, 16001))) / 2.0
    z = z[z > 0]
    t = 2.0 * z * z / (clip * clip) - 1.0
    y = (cdf(z) - 0.5) / z  # R at t; the error of Φ is z times R's
    weights = z.copy()
    poly = np.polynomial.Chebyshev.fit(t, y, degree, domain=[-1.0, 1.0], w=weights)
    for _ in range(iterations):
        err = np.abs(z * (poly(t) - y))
        weights = weights * (1.0 + err / err.max())
        poly = np.polynomial.Chebyshev.fit(t, y, degree, domain=[-1.0, 1.0], w=weights)
    return poly.convert(kind=np.polynomial.Polynomial).coef


def cdf32(coef: np.ndarray, clip: float, z: np.ndarray) -> np.ndarray:
    """The device formula in float32: clamp, t, Horner, clamp to [0, 1]."""
    zc = np.clip(z.astype(np.float32), np.float32(-clip), np.float32(clip))
    t = (zc * zc * np.float32(2.0 / (clip * clip)) - np.float32(1.0)).astype(np.float32)
    c = coef.astype(np.float32)
    r = np.full_like(t, c[-1])
    for k in c[-2::-1]:
        r = (r * t + k).astype(np.float32)
    near = np.clip(np.float32(0.5) + zc * r, np.float32(0.0), np.float32(1.0))
    return np.where(z >= clip, 1.0, np.where(z <= -clip, 0.0, near)).astype(np.float32)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--degree", type=int, default=12)
    ap.add_argument("--clip", type=float, default=5.0)
    args = ap.parse_args(argv)
    coef = fit(args.degree, args.clip)
    z = np.linspace(-9.0, 9.0, 400001)
    ref = cdf(z)
    zc = np.clip(z, -args.clip, args.clip)
    v64 = 0.5 + zc * np.polynomial.Polynomial(coef)(2.0 * zc * zc / args.clip ** 2 - 1.0)
    v32 = cdf32(coef, args.clip, z).astype(np.float64)
    for name, v in (("float64", v64), ("float32", v32)):
        print(f"degree {args.degree}, clip {args.clip:g}, {name}: max |error| "
              f"{np.abs(v - ref).max():.2e}")
    print("coefficients, highest degree first:")
    for c in coef[::-1]:
        print(f"    {c:.9e},")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
