"""Univariate piecewise polynomials (clbl/bandlimit/piecewise.py), their exact blur
(pwblur.py) and the forms of several atoms (forms.py):

- the algebra's normal form: equivalent spellings reach one value (so they emit one code);
- the blur against brute-force quadrature for every kernel, at widths on both sides of every
  switch (the periodic cap, the aperiodic span), and its limits w → 0 (f) and w → ∞ (mean);
- the IR emission evaluated in float32 against the float64 reference;
- discrete atoms: the checker's parities and exclusive-ors reach one separable form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from clbl.bandlimit import forms as F
from clbl.bandlimit import piecewise as pw
from clbl.bandlimit import pwblur
from clbl.bandlimit.primitives import KERNELS, SQRT3, SQRT6
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir

X = pw.VARIABLE


def c(v):
    return pw.constant(v)


def fract(f):
    return pw.compose(F.FRACT, f)


def step(f):  # H(f), 1 where f >= 0
    return pw.compose(F.STEP_GE, f)


def floor(f):
    return pw.add(f, pw.scale(fract(f), -1.0))


def smooth(a, b, f):
    t = pw.compose(F.clamp_outer(0.0, 1.0), pw.scale(pw.add(f, c(-a)), 1.0 / (b - a)))
    return pw.mul(pw.mul(t, t), pw.add(c(3.0), pw.scale(t, -2.0)))


FUNCTIONS = {
    "pulse": step(pw.add(c(0.5), pw.scale(fract(X), -1.0))),
    "triangle": pw.compose(F.ABS, pw.add(fract(X), c(-0.5))),
    "square of a sawtooth": pw.mul(pw.add(fract(X), c(-0.5)), pw.add(fract(X), c(-0.5))),
    "floor": floor(X),
    "smooth stripe of period 0.5": smooth(0.2, 0.4, fract(pw.scale(X, 2.0))),
    "step": step(X),
    "ramp x² from 0.3": pw.mul(step(pw.add(X, c(-0.3))), pw.mul(X, X)),
    "clamp": pw.compose(F.clamp_outer(0.0, 1.0), X),
    "clamp to [0.2, 0.8]": pw.compose(F.clamp_outer(0.2, 0.8), X),
    "smoothstep of a clamp": smooth(0.0, 1.0, pw.compose(F.clamp_outer(0.2, 0.8), X)),
    "band of two smoothsteps": pw.mul(smooth(0.0, 0.35, X),
                                      pw.add(c(1.0), pw.scale(smooth(0.65, 1.0, X), -1.0))),
    "abs with steps": pw.add(pw.compose(F.ABS, X), step(pw.add(X, c(-1.0)))),
}
# both sides of every switch: the periodic caps (Gaussian 0.1, box 0.25/√3 = 0.144, tent
# 0.25/√6 = 0.102 periods; the smooth stripe's period is 0.5), and the aperiodic spans (band,
# abs with steps: 1, over √3 and √6 for box and tent)
WIDTHS = [1e-3, 0.01, 0.05, 0.0509, 0.0512, 0.071, 0.073, 0.099, 0.101, 0.103, 0.143, 0.145,
          0.199, 0.201, 0.3, 0.407, 0.41, 0.57, 0.58, 1.0, 1.5, 3.0, 30.0]
XS = np.linspace(-2.3, 2.7, 61)
GL_T, GL_W = np.polynomial.legendre.leggauss(8)


def pdf(kernel, e, w):
    if kernel == "gauss":
        return np.exp(-0.5 * (e / w) ** 2) / (w * math.sqrt(2 * math.pi))
    if kernel == "box":
        return np.where(np.abs(e) < SQRT3 * w, 1.0 / (2 * SQRT3 * w), 0.0)
    t = SQRT6 * w
    return np.maximum(1.0 - np.abs(e) / t, 0.0) / t


def breakpoints(f: pw.Uni, lo: float, hi: float) -> list[float]:
    out = list(f.aper.breaks)
    if f.per is not None:
        t = f.per.period
        out += [k * t + b for k in range(math.floor(lo / t) - 1, math.ceil(hi / t) + 2)
                for b in f.per.breaks]
    return out


def brute(f: pw.Uni, kernel: str, xs, w):
    """∫ f(x − e) k(e) de by 8-point Gauss–Legendre on 256 panels, split at the kernel's
    kink and at every breakpoint of f, so no jump or kink falls inside a panel."""
    half = {"gauss": 10.0, "box": SQRT3, "tent": SQRT6}[kernel] * w
    breaks = breakpoints(f, xs.min() - half, xs.max() + half)
    out = []
    for x in xs:
        cuts = [x - b for b in breaks if abs(x - b) < half]
        edges = np.unique(np.concatenate([np.linspace(-half, half, 257), cuts]))
        mid, h = (edges[1:] + edges[:-1]) / 2, (edges[1:] - edges[:-1]) / 2
        e = mid[:, None] + h[:, None] * GL_T
        out.append(np.sum(f(x - e) * pdf(kernel, e, w) * h[:, None] * GL_W))
    return np.array(out)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", FUNCTIONS)
def test_blur_matches_quadrature(name, kernel):
    f = FUNCTIONS[name]
    for w in WIDTHS:
        got = pwblur.blur(f, XS, np.full_like(XS, w), kernel)
        want = brute(f, kernel, XS, w)
        scale = max(1.0, np.abs(want).max())
        # the Gaussian's periodic sum leaves out copies weighing Φ(−5) < 3e-7 per unit jump
        tol = 1e-6 if kernel == "gauss" else 1e-9
        assert np.abs(got - want).max() <= tol * scale, (name, kernel, w)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", FUNCTIONS)
def test_blur_limits(name, kernel):
    f = FUNCTIONS[name]
    inside = XS[np.all(np.abs(XS[:, None] - np.array(breakpoints(f, -3, 3))[None]) > 1e-3,
                       axis=1)]
    np.testing.assert_allclose(pwblur.blur(f, inside, np.zeros_like(inside), kernel), f(inside),
                               atol=1e-12)
    if f.per is not None and not f.aper.breaks and f.aper.degree == 0:  # periodic: the mean
        far = pwblur.blur(f, XS, np.full_like(XS, 50.0), kernel)
        np.testing.assert_allclose(far, f.aper.polys[0][0], atol=1e-3)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", FUNCTIONS)
def test_ir_emission_in_float32_matches_the_reference(name, kernel):
    f = FUNCTIONS[name]
    uv, sigma = N.Input("uv", "vec2"), N.Input("sigma", "vec2")
    root = pwblur.blur(f, B.component(uv, 0), B.component(sigma, 0), kernel, pwblur.IROps())
    xs = np.linspace(-40, 40, 1601).astype(np.float32)
    for w in [0.0, 1e-5, *WIDTHS, 1e3]:
        inputs = {"uv": np.stack([xs, xs], 1), "sigma": np.full((xs.size, 2), w, np.float32)}
        got = evaluate_ir(root, inputs)
        x64 = xs.astype(np.float64)
        want = pwblur.blur(f, x64, np.full_like(x64, np.float32(w)), kernel) if w else f(x64)
        scale = np.maximum(1.0, np.abs(want))
        off = np.abs(got - want) / scale
        if w <= 1e-4:  # a jump this sharp moves by float32's rounding of its breakpoint
            off = off[np.all(np.abs(x64[:, None] - np.array(breakpoints(f, -41, 41))[None])
                             > 1e-3, axis=1)]
        assert off.max() <= 5e-6, (name, kernel, w)


OUTERS = {"step_ge": F.STEP_GE, "step_gt": F.STEP_GT, "abs": F.ABS, "sign": F.SIGN,
          "ramp": F.RAMP, "fract": F.FRACT, "saturate": F.clamp_outer(0.0, 1.0),
          "clamp interior": F.clamp_outer(0.2, 0.8), "clamp negative": F.clamp_outer(-1.5, -0.25)}


@pytest.mark.parametrize("name", OUTERS)
def test_outer_pieces_are_their_point_function(name):
    """An outer's pieces hold polynomials in y − (their piece's left break): a clamp to
    [0.2, 0.8] once had its middle piece written as y, so every composition with it was off
    by 0.2 (smoothstep(0, 1, clamp(s, 0.2, 0.8)) band-limited to the wrong value)."""
    phi = OUTERS[name]
    ys = np.linspace(-3.1, 3.3, 257)
    ys = ys[np.all(np.abs(ys[:, None] - np.asarray(phi.pieces.breaks or [99.0])) > 1e-9, axis=1)]
    np.testing.assert_allclose(phi.pieces(ys), [phi.point(float(y)) for y in ys], atol=1e-12)


def test_spellings_reach_one_value():
    pulse = FUNCTIONS["pulse"]
    spelled = {
        "floor(x + 0.5) - floor(x), complemented": pw.add(c(1.0), pw.scale(
            pw.add(floor(pw.add(X, c(0.5))), pw.scale(floor(X), -1.0)), -1.0)),
        "step of 2·fract(x) − 1": step(pw.add(c(1.0), pw.scale(fract(X), -2.0))),
        "0.5 + 0.5·sign(0.5 − fract x)": pw.add(c(0.5), pw.scale(
            pw.compose(F.SIGN, pw.add(c(0.5), pw.scale(fract(X), -1.0))), 0.5)),
        "over two periods": step(pw.add(c(0.5), pw.scale(fract(pw.add(X, c(2.0))), -1.0))),
    }
    for name, f in spelled.items():
        assert f == pulse, name
    assert pw.compose(F.ABS, pw.add(fract(X), c(-0.5))) == pw.compose(
        F.ABS, pw.add(c(0.5), pw.scale(fract(X), -1.0)))


def test_mod_of_a_staircase_is_periodic():
    # mod(floor(x), 2) = 2·fract(floor(x)/2): 0 on [0, 1), 1 on [1, 2), period 2
    parity = pw.scale(fract(pw.scale(floor(X), 0.5)), 2.0)
    assert parity.per is not None and parity.per.period == 2.0
    xs = np.linspace(-5, 5, 1001) + 1e-3
    np.testing.assert_array_equal(parity(xs), np.mod(np.floor(xs), 2.0))
    # a constant piece exactly on step's breakpoint takes the exact value: step(1, parity)
    assert pw.compose(F.STEP_GE, pw.add(parity, c(-1.0))) == parity


def test_outside_the_class_is_unsupported():
    with pytest.raises(pw.Unsupported):
        pw.mul(X, fract(X))  # a ramp times a periodic function
    with pytest.raises(pw.Unsupported):
        fract(pw.mul(X, X))  # infinitely many breakpoints
    with pytest.raises(pw.Unsupported):
        pw.add(fract(X), fract(pw.scale(X, math.sqrt(2.0))))  # incommensurate periods


def _atom_form(atom: int, u: pw.Uni) -> F.Form:
    return F.make_form([(1.0, ((atom, u),))])


def test_checker_spellings_reach_one_separable_form():
    s, t = _atom_form(0, X), _atom_form(1, X)
    # mod(floor(s) + floor(t), 2) as 2·fract((floor s + floor t) / 2)
    parity = F.scale(F.apply(F.FRACT, F.scale(F.add(F.floor(s), F.floor(t)), 0.5)), 2.0)
    # abs(q.x − q.y) with q = step(0.5, fract(uv / 2))
    q = [F.apply(F.STEP_GE, F.add(F.apply(F.FRACT, F.scale(a, 0.5)), F.constant(-0.5)))
         for a in (s, t)]
    xor = F.apply(F.ABS, F.sub(q[0], q[1]))
    assert parity == xor
    assert len(parity.terms) <= 3 and all(len(fs) <= 2 for _, fs in parity.terms)
    rng = np.random.default_rng(0)
    ss, tt = rng.uniform(-6, 6, 500), rng.uniform(-6, 6, 500)
    from clbl.bandlimit.recognize import evaluate

    np.testing.assert_array_equal(evaluate(parity, [ss, tt]),
                                  np.mod(np.floor(ss) + np.floor(tt), 2.0))


def test_discrete_lattice_with_one_continuous_atom():
    # fract(s + floor(t)) = fract(s): the staircase of t vanishes modulo 1
    s, t = _atom_form(0, X), _atom_form(1, X)
    assert F.apply(F.FRACT, F.add(s, F.floor(t))) == F.apply(F.FRACT, s)
    # step(0.5, s·step(0, t)): a step of s on the half-plane t >= 0
    gated = F.apply(F.STEP_GE, F.add(F.mul(s, F.apply(F.STEP_GE, t)), F.constant(-0.5)))
    from clbl.bandlimit.recognize import evaluate

    rng = np.random.default_rng(1)
    ss, tt = rng.uniform(-3, 3, 400), rng.uniform(-3, 3, 400)
    np.testing.assert_array_equal(evaluate(gated, [ss, tt]),
                                  (ss * (tt >= 0) >= 0.5).astype(float))
    with pytest.raises(pw.Unsupported):
        F.apply(F.FRACT, F.add(s, t))  # two continuous atoms


def test_a_checkers_gaussian_blur_does_each_axis_work_once_and_each_form_where_it_is_taken():
    """Work counted in the band-limited checker (replace-all, Gaussian), not seconds: each
    break's nearest copy (2 CDFs per axis: 2 breaks), one Fourier series per axis shared by
    the products 0.5 ± P (2 exps), its zero coefficients dropped (a square wave's sines of odd
    harmonics only), and the near and far forms each behind a lazy select (a Guard with a
    condition) whose OpenCL print runs it where a lane needs it; the footprint's cross term
    (clbl.bandlimit.cross) is one correction for both products, three exps for each pair of
    the odd harmonics it takes, behind a lazy select of its own, its waves the far form's."""
    from clbl.bandlimit.transform import bandlimit
    from clbl.ir.loops import walk_all
    from clbl.render import ShaderProgram
    from clbl.shader import load

    root = bandlimit(load("shaders/checker.glsl").root, "all", "gauss").root
    nodes = walk_all(root)
    steps = [e for e in nodes if isinstance(e, N.BLCall) and e.prim == "step0_gauss"]
    exps = [e for e in nodes if isinstance(e, N.Call) and e.fn == "exp"]
    sines = [e for e in nodes if isinstance(e, N.Call) and e.fn in ("sin", "cos")]
    lazy = [e for e in nodes if isinstance(e, N.Guard) and e.cond is not None]
    pairs = 4  # (the checker's bilinear part keeps four harmonics: cross.spectrum)
    # (its waves: a cosine and a sine on each axis, the third harmonic's by the addition
    # theorem)
    assert (len(steps), len(exps), len(sines)) == (4, 2 + 3 * pairs, 4 + 2 * 2)
    assert len(lazy) == 4 + 2  # (two Guards a lazy select, one select per axis, one for Δ)
    assert ShaderProgram(root).source.count("if (CLBL_ANY(") >= 4

