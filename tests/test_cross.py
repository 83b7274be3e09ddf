"""The footprint's cross term in products of periodic factors (clbl/bandlimit/cross.py): the
corrected blur against a correlated Monte Carlo blur, no change where the atoms are
independent, and the checker on a rotated view nearer its truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from clbl.bandlimit import cross, pwblur
from clbl.bandlimit import piecewise as pw
from clbl.bandlimit.transform import bandlimit
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.shader import from_source

CHECKER = ("float shade(vec2 uv) { float a = floor(uv.s + 0.5) - floor(uv.s);"
           " float b = floor(uv.t + 0.5) - floor(uv.t); return a * b + (1.0 - a) * (1.0 - b); }")
# (a Uni is its mean and a zero-mean periodic part)
SQUARE = pw.Pieces((0.0, 0.5), ((0.5,), (-0.5,)), 1.0)  # ½ + this: 1 on [0, ½), 0 on [½, 1)
RAMP = pw.Pieces((0.0,), ((-0.5, 1.0),), 1.0)  # ½ + this: the sawtooth fract(x)


def _monte_carlo(f1, f2, m1, m2, w1, w2, rho, n=400_000, seed=0):
    z = np.random.default_rng(seed).standard_normal((2, n))
    x = m1 + w1 * z[0]
    y = m2 + w2 * (rho * z[0] + math.sqrt(1.0 - rho * rho) * z[1])
    return float(np.mean(f1(x) * f2(y)))


def _uni(p):
    return pw.Uni(pw.const_pieces(0.5), p)


def _separable_gauss(p, m, w):
    return float(pwblur.blur(_uni(p), np.float64(m), np.float64(w), "gauss"))


def _corrected(p1, p2, m1, m2, w1, w2, rho):
    ops = pwblur.NumpyOps()
    terms = cross.spectrum([(1.0, p1, p2)])
    delta = cross.correction(ops, terms, np.float64(m1), np.float64(m2), np.float64(w1 * w1),
                             np.float64(w2 * w2), np.float64(rho * w1 * w2))
    return _separable_gauss(p1, m1, w1) * _separable_gauss(p2, m2, w2) + float(delta)


@pytest.mark.parametrize("parts", ["square-square", "square-ramp"])
@pytest.mark.parametrize("w", [0.05, 0.1, 0.3, 1.0])
@pytest.mark.parametrize("rho", [0.5, 0.9, -0.97])
def test_the_correction_gives_the_correlated_gaussian_blur(parts, w, rho):
    p1, p2 = (SQUARE, SQUARE) if parts == "square-square" else (SQUARE, RAMP)
    f1, f2 = _uni(p1), _uni(p2)
    rng = np.random.default_rng(1)
    worst_fixed, worst_separable = 0.0, 0.0
    for m1, m2 in rng.uniform(0.0, 1.0, (6, 2)):
        truth = _monte_carlo(f1, f2, m1, m2, w, 1.3 * w, rho)
        separable = _separable_gauss(p1, m1, w) * _separable_gauss(p2, m2, 1.3 * w)
        worst_fixed = max(worst_fixed, abs(_corrected(p1, p2, m1, m2, w, 1.3 * w, rho) - truth))
        worst_separable = max(worst_separable, abs(separable - truth))
    # (Monte Carlo's own error at 400,000 points: about 0.002 at worst on a 0/1 product)
    assert worst_fixed <= worst_separable + 0.004, (worst_fixed, worst_separable)
    if parts == "square-square":  # (the harmonics left out: up to 0.035 with ρ → ±1)
        assert worst_fixed < 0.04, (worst_fixed, worst_separable)
        assert worst_fixed <= 0.35 * worst_separable + 0.004, (worst_fixed, worst_separable)


def test_independent_atoms_keep_the_separable_blur():
    ops = pwblur.NumpyOps()
    terms = cross.spectrum([(1.0, SQUARE, SQUARE)])
    for w in (0.01, 0.05, 0.3):
        delta = cross.correction(ops, terms, np.float64(0.3), np.float64(0.8), np.float64(w * w),
                                 np.float64(w * w), np.float64(0.0))
        assert float(delta) == 0.0


def test_the_narrow_footprint_is_left_to_the_separable_blur():
    # below NARROW periods the truncated harmonics would ring: no correction at all
    ops = pwblur.NumpyOps()
    w = 0.9 * cross.NARROW / 5.0  # (in periods of the checker's fifth harmonic, left out)
    delta = cross.correction(ops, cross.spectrum([(1.0, SQUARE, SQUARE)]), np.float64(0.3),
                             np.float64(0.8), np.float64(w * w), np.float64(w * w),
                             np.float64(0.9 * w * w))
    assert float(delta) == 0.0


def test_one_function_split_two_ways_keeps_one_spectrum():
    """(½ + P)(½ + Q) + (½ − P)(½ − Q) is ½ + 2PQ: the same harmonics, whichever form; and a
    part spelled over two of its periods keeps the same frequencies."""
    one = cross.spectrum([(1.0, SQUARE, SQUARE), (1.0, pw.shape(SQUARE)[1], SQUARE)])
    two = cross.spectrum([(2.0, SQUARE, SQUARE)])
    assert [t[:2] for t in one[0]] == [t[:2] for t in two[0]] == [
        (1.0, 1.0), (1.0, 3.0), (3.0, 1.0), (3.0, 3.0)]
    assert one[1] == two[1] == (5.0, 5.0)
    doubled = pw.Pieces((0.0, 0.5, 1.0, 1.5), ((0.5,), (-0.5,), (0.5,), (-0.5,)), 2.0)
    again = cross.spectrum([(2.0, doubled, SQUARE)])
    assert [t[:2] for t in again[0]] == [t[:2] for t in two[0]] and again[1] == two[1]
    for a, b in zip(again[0], two[0]):
        assert abs(a[2] - b[2]) < 1e-9 and abs(a[3] - b[3]) < 1e-9


def _checker_at(sigma, sigma_st, points=64, seed=3):
    """The band-limited checker (replace-all, Gaussian) at random uv under one footprint."""
    shader = from_source(CHECKER)
    out = bandlimit(shader.root, "all", "gauss", "gradient").root
    uv = np.random.default_rng(seed).uniform(-4.0, 4.0, (points, 2)).astype(np.float32)
    inputs = {"uv": uv, "sigma": np.tile(np.float32(sigma), (points, 1)),
              "sigma_st": np.full(points, sigma_st, np.float32)}
    return uv, np.asarray(evaluate_ir(out, inputs), np.float64)


def test_the_band_limited_checker_follows_a_correlated_footprint():
    s, rho = 0.2, 0.9
    uv, got = _checker_at((s, s), rho * s * s)
    square = lambda x: (np.mod(x, 1.0) < 0.5).astype(np.float64)  # noqa: E731
    truth = np.array([_monte_carlo(square, square, u, v, s, s, rho, n=100_000)
                      + _monte_carlo(lambda x: 1 - square(x), lambda x: 1 - square(x), u, v, s,
                                     s, rho, n=100_000) for u, v in uv])
    _, separable = _checker_at((s, s), 0.0)
    separable_truth = np.array([
        _monte_carlo(square, square, u, v, s, s, 0.0, n=100_000)
        + _monte_carlo(lambda x: 1 - square(x), lambda x: 1 - square(x), u, v, s, s, 0.0,
                       n=100_000) for u, v in uv])
    assert np.sqrt(np.mean((got - truth) ** 2)) < 0.01
    # (and at an axis-aligned footprint, the separable blur, which is exact there)
    assert np.sqrt(np.mean((separable - separable_truth) ** 2)) < 0.005


def test_the_checkers_two_products_share_one_lazy_correction():
    out = bandlimit(from_source(CHECKER).root, "all", "tent", "gradient").root
    seen, stack, guards, exps = set(), [out], 0, 0
    while stack:  # (a guard's fallback is no child: walk it too)
        e = stack.pop()
        if id(e) in seen:
            continue
        seen.add(id(e))
        guards += isinstance(e, N.Guard) and e.cond is not None
        exps += isinstance(e, N.Call) and e.fn == "exp"
        stack.extend(e.children())
        if isinstance(e, N.Guard):
            stack.append(e.fallback)
    assert guards >= 1
    # (½ + P)(½ + Q) and (½ − P)(½ − Q): one correction, of the four harmonics a checker
    # keeps, three exponentials each
    assert exps == 3 * 4


@pytest.mark.parametrize("kernel", ["gauss", "tent"])
def test_a_split_keeps_its_lazy_sides_inside_the_loop(kernel):
    """The split rule's points are a kept loop; the cross term (and the Gaussian's forms) are
    lazy selects inside it that read the moved point: numpy and OpenCL compute them alike."""
    from clbl.bandlimit.transform import split_shader
    from clbl.render import ShaderProgram

    closed = bandlimit(from_source(CHECKER).root, "all", kernel, "gradient").root
    root = split_shader(closed, 3, kernel).root
    n = 256
    rng = np.random.default_rng(0)
    inputs = {"uv": rng.uniform(-3, 3, (n, 2)).astype(np.float32),
              "sigma": np.full((n, 2), 0.2, np.float32),
              "sigma_st": np.full(n, 0.03, np.float32)}
    numpy = np.asarray(evaluate_ir(root, inputs))
    device = np.asarray(ShaderProgram(root).evaluate(inputs)).reshape(numpy.shape)
    assert np.isfinite(numpy).all()
    np.testing.assert_allclose(device, numpy, atol=1e-5)
