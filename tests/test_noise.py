"""The noise builtins pnoise and gabor: numpy vs OpenCL vs GLSL (OpenGL), statistics,
determinism, vector-argument lowering, and the band-limited rules against brute-force 2-D
Gaussian convolution (the CASES table of test_bandlimit.py is 1-D; these are its noise rows).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from clbl import noise as Z
from clbl.bandlimit import noise as BN
from clbl.bandlimit.derivatives import Derivative
from clbl.bandlimit.primitives import KERNELS
from clbl.bandlimit.rules import RULES, Options
from clbl.bandlimit.transform import bandlimit
from clbl.builtins import BUILTINS
from clbl.codegen.glsl import library
from clbl.codegen.opencl import shade_function
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.render import ShaderProgram
from clbl.shader import from_source

NOISE = """vec3 shade(vec2 uv) {
    return vec3(pnoise(uv), gabor(uv * 0.5, 1.3, 0.6), gabor(uv.yx, 3.0, 2.2) + pnoise(uv * 7.0));
}"""


def _points(n=8192, span=40.0, seed=0):
    return np.random.default_rng(seed).uniform(-span, span, (n, 2)).astype(np.float32)


def _expected(uv):
    return np.stack([Z.pnoise(uv), Z.gabor(uv * np.float32(0.5), 1.3, 0.6),
                     Z.gabor(uv[:, ::-1], 3.0, 2.2) + Z.pnoise(uv * np.float32(7.0))], axis=1)


@functools.lru_cache(maxsize=1)
def _shader():
    return from_source(NOISE)


def test_permutation_table_is_one_shuffle_emitted_everywhere():
    assert sorted(Z.PERM) == list(range(256)) and Z.PERM != list(range(256))
    numbers = Z.PERM + Z.PERM
    text = Z.opencl_table()
    assert [int(v) for v in text[text.index("{") + 1:text.rindex("}")].split(",")] == numbers
    from clbl.library.registry import TABLES
    words = TABLES["clbl_perm_bytes"].values  # the shading languages' copy, 4 bytes a word
    assert [(words[i // 4] >> (8 * (i % 4))) & 255 for i in range(256)] == Z.PERM
    from importlib import resources
    # the table lives only in clbl/noise.py
    assert "clbl_perm[512] =" not in resources.files("clbl.kernels").joinpath("noise.cl").read_text()


def test_declarations():
    for name in ("pnoise", "gabor"):
        b = BUILTINS[name]
        assert b.vector_args and b.candidate and not b.geometric
    assert BUILTINS["gabor"].signatures == (("PFF", "F"),)


def test_lowering_passes_vectors_whole():
    text = shade_function(_shader().root)
    assert text.count("clbl_pnoise(") == 2 and text.count("clbl_gabor(") == 2
    bl = shade_function(bandlimit(_shader().root, "all", "gauss").root)
    assert bl.count("clbl_bl_gabor(") == 2 and bl.count("clbl_bl_pnoise_gauss(") == 2
    call = bl[bl.index("clbl_bl_gabor("):]
    assert call[:call.index(";")].count(",") == 5  # (x, y, w_s, w_t, frequency, orientation)


@pytest.mark.parametrize("lanes", [16, 1])
def test_opencl_matches_numpy(lanes):
    uv = _points()
    got = ShaderProgram(_shader().root, lanes=lanes).evaluate({"uv": uv})
    assert np.abs(got - _expected(uv)).max() <= 1e-5


def test_interpreter_and_ir_match_numpy():
    from clbl.lang.interp import evaluate

    uv = _points(2048)
    assert np.array_equal(evaluate(_shader().checked, {"uv": uv}), _expected(uv))
    assert np.array_equal(evaluate_ir(_shader().root, {"uv": uv}), _expected(uv))


def test_statistics_and_determinism():
    uv = _points(200000, 200.0, 5)
    n = Z.pnoise(uv)
    assert abs(n.mean()) < 0.01 and 0.2 < n.std() < 0.35 and np.abs(n).max() <= 1.0
    assert np.array_equal(n, Z.pnoise(uv.copy()))
    lattice = np.floor(uv)  # zero at every lattice point
    assert np.all(Z.pnoise(lattice) == 0)
    for f, om in ((0.5, 0.0), (1.5, 1.0), (4.0, 2.5)):
        g = Z.gabor(uv[:60000], f, om)
        assert abs(g.mean()) < 0.05 and 0.85 < g.var() < 1.15, (f, g.mean(), g.var())
        assert np.array_equal(g, Z.gabor(uv[:60000], f, om))


def test_gabor_is_oriented():
    # the spectrum concentrates at ±F(cos ω, sin ω): along the orientation it oscillates
    # with period 1/F, across it it is smooth (varies at the envelope scale only)
    t = np.linspace(0, 20, 4001, dtype=np.float32)
    om = 0.7
    along = np.stack([t * np.cos(om), t * np.sin(om)], 1).astype(np.float32) + 0.3
    across = np.stack([-t * np.sin(om), t * np.cos(om)], 1).astype(np.float32) + 0.3
    rough = [np.mean(np.diff(Z.gabor(p, 4.0, om)) ** 2) for p in (along, across)]
    assert rough[0] > 5 * rough[1]


# ---- GLSL through OpenGL: pixel centres map exactly to points ----------------------------

_FRAG = """#version 330 core
out vec4 frag_color;
{lib}
void main()
{{
    vec2 uv = (gl_FragCoord.xy - 0.5) * 0.125 - 8.0;
    vec2 sigma = (gl_FragCoord.xy - 0.5) * 0.0078125;  // 0 .. 1, exact
    frag_color = vec4(shade_bl(uv, sigma), 1.0);
}}
"""


def _gl_render(root, size=128):
    import moderngl

    from clbl.export.gl import _VERTEX

    ctx = moderngl.create_standalone_context(backend="egl")
    prog = ctx.program(vertex_shader=_VERTEX, fragment_shader=_FRAG.format(lib=library(root)))
    tri = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
    vao = ctx.vertex_array(prog, [(tri, "2f", "in_pos")])
    fbo = ctx.framebuffer(color_attachments=[ctx.texture((size, size), 4, dtype="f4")])
    fbo.use()
    vao.render(moderngl.TRIANGLES)
    img = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(size, size, 4)
    ctx.release()
    iy, ix = np.mgrid[0:size, 0:size]
    uv = np.stack([ix, iy], -1).reshape(-1, 2).astype(np.float32) * np.float32(0.125) - 8
    return img[..., :3].reshape(-1, 3), uv


def test_glsl_matches_numpy():
    got, uv = _gl_render(_shader().root)
    assert np.abs(got - _expected(uv)).max() <= 1e-4


def test_glsl_band_limited_matches_opencl():
    src = """vec3 shade(vec2 uv) { vec2 q = uv * vec2(0.1, 0.3);
        return vec3(pnoise(q * 20.0), gabor(q, 1.3, 0.6), gabor(q * 4.0, 2.0, 1.1)); }"""
    root = bandlimit(from_source(src).root, "all", "gauss").root
    got, uv = _gl_render(root)  # footprint σ = pixel index / 128, from 0 to 1 per axis
    sigma = (uv + np.float32(8)) * np.float32(0.0625)
    ref = ShaderProgram(root).evaluate({"uv": uv, "sigma": sigma})
    assert np.abs(got - ref).max() <= 1e-4


# ---- band-limited rules ------------------------------------------------------------------

def _gauss_nodes(sig, h_abs):
    h = min(0.25, h_abs / sig)  # spacing in units of σ; the trapezoid rule is spectral here
    e = np.arange(-7.0, 7.0 + 1e-9, h)
    w = np.exp(-e * e / 2)
    return e, w / w.sum()


def _brute(f, p, ss, st, h_abs):
    """∫∫ f(p + (x, y)) N(x; σ_s²) N(y; σ_t²), on a grid finer than f's features."""
    es, ws = _gauss_nodes(ss, h_abs)
    et, wt = _gauss_nodes(st, h_abs)
    x = p[:, 0, None, None] + ss * es[None, :, None] + 0 * et[None, None, :]
    y = p[:, 1, None, None] + st * et[None, None, :] + 0 * es[None, :, None]
    v = f(np.stack([x, y], -1)).astype(np.float64)
    return (v * ws[None, :, None] * wt[None, None, :]).sum((1, 2))


def _rule(name, kernel, *scalars):
    """The rule applied to p = Input('p') with width Input('w'), as an evaluable IR root."""
    p, w = N.Input("p", "vec2"), N.Input("w", "vec2")
    args = (p,) + tuple(N.Const(float(c), "float") for c in scalars)
    assert RULES[name].argument(args) is p
    return RULES[name].apply(args, w, Options(kernel))


GABOR_WIDTHS = [(1e-3, 1e-3), (0.01, 0.2), (0.05, 0.05), (0.1, 0.45), (0.3, 0.3), (1.0, 0.1),
                (1.0, 1.0)]


def _within_cap(ss, st) -> bool:
    return max(ss, st) ** 2 + BN.S0_SQ <= BN.GABOR_VAR_CAP


@pytest.mark.parametrize("f, om", [(1.0, 0.4), (3.0, 2.0)])
def test_gabor_rule_matches_brute_force(f, om):
    pts = np.random.default_rng(1).uniform(-4, 4, (6, 2))
    root = _rule("gabor", "gauss", f, om)
    s0 = math.sqrt(BN.S0_SQ)
    for ss, st in GABOR_WIDTHS:
        exact = _brute(lambda q: Z.gabor(q.astype(np.float32), f, om), pts, ss, st, s0 / 3)
        w = np.tile(np.float32([ss, st]), (len(pts), 1))
        # the closed form, summed as far as the envelope reaches: exact at every width
        assert np.abs(BN.gabor_bl(pts, w, f, om, max_cells=8) - exact).max() <= 1e-5  # 2e-6
        if _within_cap(ss, st):  # the rule as used: exact up to the cap
            got = evaluate_ir(root, {"p": pts.astype(np.float32), "w": w})
            assert np.abs(got - exact).max() <= 1e-3, (ss, st)
            assert np.abs(BN.gabor_bl(pts, w, f, om) - exact).max() <= 1e-5


@pytest.mark.parametrize("f, om", [(1.0, 0.4), (2.5, -0.9)])
def test_gabor_rule_beyond_the_cap_keeps_the_variance(f, om):
    # Beyond GABOR_VAR_CAP the rule sums the widest exact envelope, rescaled to the exact
    # filtered noise's std: the variance stays right while the pattern drifts (measured
    # RMSE / std 0.22-0.31 at sigma 0.6 and 0.66-0.79 at 1.0; zero would give 1.0).
    pts = np.random.default_rng(5).uniform(-40, 40, (8000, 2))
    for sigma, bound in [(0.6, 0.35), (1.0, 0.85)]:
        assert not _within_cap(sigma, sigma)
        w = np.full_like(pts, sigma)
        exact = BN.gabor_bl(pts, w, f, om, max_cells=10)
        capped = BN.gabor_bl(pts, w, f, om)
        assert abs(capped.std() / exact.std() - 1) < 0.05
        assert np.sqrt(np.mean((capped - exact) ** 2)) / exact.std() < bound


def test_gabor_rule_limits_and_fallbacks():
    pts = _points(512, 10.0, 2)
    tiny = np.full_like(pts, 1e-7)
    assert np.abs(BN.gabor_bl(pts, tiny, 2.0, 0.3) - Z.gabor(pts, 2.0, 0.3)).max() <= 1e-5
    wide = BN.gabor_bl(pts, np.full_like(pts, 1.4), 2.0, 0.3)
    assert np.abs(wide).max() < 0.5 * np.abs(Z.gabor(pts, 2.0, 0.3)).max()
    for kernel in ("box", "tent"):
        assert ("gabor", kernel) in BN.FALLBACKS
        assert "Gaussian" in BN.NOISE_PRIMITIVES[f"gabor_{kernel}"].note


@pytest.mark.parametrize("kernel", KERNELS)
def test_band_limited_noise_opencl_matches_numpy(kernel):
    uv = _points(4096, 30.0, 3)
    sigma = np.exp(np.random.default_rng(4).uniform(np.log(1e-3), np.log(1.5), uv.shape))
    src = "vec3 shade(vec2 uv) { return vec3(pnoise(uv), gabor(uv, 1.7, 0.9), 0.0); }"
    root = bandlimit(from_source(src).root, "all", kernel).root
    inputs = {"uv": uv, "sigma": sigma.astype(np.float32)}
    got = ShaderProgram(root).evaluate(inputs)
    assert np.abs(got - evaluate_ir(root, inputs)).max() <= 1e-4



GABOR_LANES = """vec3 shade(vec2 uv) {
    return vec3(gabor(uv, 1.7, 0.9), gabor(uv * 3.0, 0.6, 2.4), gabor(uv, 4.0, uv.x));
}"""


@functools.lru_cache(maxsize=1)
def _gabor_lanes_case():
    """Points near the origin and far out (negative lattice indices, uint32 wrap-around in the
    cell hash), with per-point footprints cycling through 7 widths per axis, so consecutive
    points -- the lanes of one vector -- reach between 1 and 6 (the cap) cells, differently
    per axis and per lane."""
    rng = np.random.default_rng(11)
    n = 2048
    uv = np.concatenate([rng.uniform(-40, 40, (n // 2, 2)),
                         rng.uniform(-3e4, 3e4, (n // 2, 2))]).astype(np.float32)
    widths = np.float32([1e-3, 0.2, 0.5, 0.9, 1.2, 1.5, 3.0])
    i = np.arange(n)
    sigma = np.stack([widths[i % 7], widths[(i * 3 + 2) % 7][::-1]], 1)
    return uv, sigma


@pytest.mark.parametrize("lanes", [1, 4, 16])
def test_gabor_on_lanes_matches_numpy(lanes):
    """clbl_gabor and clbl_bl_gabor run on whole lanes; every lane count gives the numpy result,
    including vectors whose lanes visit different numbers of cells (bl_gabor)."""
    uv, sigma = _gabor_lanes_case()
    reach = np.minimum(np.ceil(4 * np.sqrt(BN.S0_SQ + sigma.astype(np.float64) ** 2)),
                       BN.GABOR_MAX_CELLS).reshape(-1, 16, 2)
    assert np.all((reach.max(1) != reach.min(1)).all(1))  # every 16-lane group mixes reaches
    assert reach.min() == 1 and reach.max() == BN.GABOR_MAX_CELLS
    root = from_source(GABOR_LANES).root
    got = ShaderProgram(root, lanes=lanes).evaluate({"uv": uv})
    assert np.abs(got - evaluate_ir(root, {"uv": uv})).max() <= 1e-5  # measured 1.3e-6
    bl = bandlimit(root, "all", "gauss").root
    inputs = {"uv": uv, "sigma": sigma}
    got_bl = ShaderProgram(bl, lanes=lanes).evaluate(inputs)
    assert np.abs(got_bl - evaluate_ir(bl, inputs)).max() <= 1e-5  # measured 6e-7
    direct = BN.gabor_bl(uv, sigma, 1.7, 0.9)  # the float64 reference itself
    assert np.abs(got_bl[:, 0] - direct).max() <= 1e-5
    if lanes != 1:  # the same terms in the same order as one lane at a time
        one = ShaderProgram(bl, lanes=1).evaluate(inputs)
        assert np.abs(got_bl - one).max() <= 1e-6  # measured 6e-8 (builtins' rounding)


# ---- pnoise: exact convolution with the separable kernel (bandlimit/noise.py) ----------

_GL6 = np.polynomial.legendre.leggauss(6)


def _kernel_nodes(x, s, kernel, pieces=32):
    """Nodes and weights (n, m) of ∫ f(x + e) K(e) de for each x (n,): the support (Gaussian:
    ±8σ) split at every lattice line, at the kernel's kink and into ``pieces`` equal parts,
    6-point Gauss–Legendre on each part (exact for box and tent: between lattice lines pnoise
    is a polynomial of degree 5 per axis)."""
    h = {"box": math.sqrt(3) * s, "tent": math.sqrt(6) * s, "gauss": 8.0 * s}[kernel]
    lattice = np.floor(x - h)[:, None] + np.arange(1, int(math.ceil(2 * h)) + 2)[None, :]
    cuts = np.sort(np.concatenate([np.clip(lattice, (x - h)[:, None], (x + h)[:, None]),
                                   x[:, None] + h * np.linspace(-1, 1, pieces + 1)], 1), 1)
    lo, hi = cuts[:, :-1, None], cuts[:, 1:, None]
    e = 0.5 * (hi - lo) * _GL6[0] + 0.5 * (hi + lo)
    d = e - x[:, None, None]
    k = {"box": np.full_like(d, 0.5 / h), "tent": np.maximum(0.0, 1.0 - np.abs(d) / h) / h,
         "gauss": np.exp(-0.5 * (d / s) ** 2) / (s * math.sqrt(2 * math.pi))}[kernel]
    return e.reshape(len(x), -1), (0.5 * (hi - lo) * _GL6[1] * k).reshape(len(x), -1)


def _brute_kernel(p, ss, st, kernel):
    """∫∫ pnoise(p + (x, y)) K_σs(x) K_σt(y) dx dy for each point (numpy pnoise, float32)."""
    ex, wx = _kernel_nodes(p[:, 0], ss, kernel)
    ey, wy = _kernel_nodes(p[:, 1], st, kernel)
    out = np.empty(len(p))
    for i in range(len(p)):
        q = np.stack(np.meshgrid(ex[i], ey[i], indexing="ij"), -1)
        out[i] = wx[i] @ Z.pnoise(q.astype(np.float32)).astype(np.float64) @ wy[i]
    return out


def _psi(t):
    """ψ0 = 1 − F(|t|), ψ1 = tψ0 on |t| < 1, F the quintic fade."""
    a = np.minimum(np.abs(t), 1.0)
    p0 = 1.0 - a * a * a * (a * (6.0 * a - 15.0) + 10.0)
    return p0, t * p0


def _pnoise_points(n, seed):
    return np.random.default_rng(seed).uniform(-30, 30, (n, 2)).astype(np.float32).astype(np.float64)


def test_pnoise_is_a_sum_of_separable_corner_terms():
    """n = Σ_ij g.x ψ1(x − i) ψ0(y − j) + g.y ψ0(x − i) ψ1(y − j) over the 2×2 corners, with
    pnoise's own hash P[P[i] + j] & 7 and gradient set, and no scaling (the rule's premise)."""
    pts = _pnoise_points(20000, 12)
    perm, gx, gy = np.array(Z.PERM * 2), np.array(Z.GRAD_X), np.array(Z.GRAD_Y)
    i0, j0 = np.floor(pts[:, 0]).astype(int), np.floor(pts[:, 1]).astype(int)
    total = 0.0
    for di in (0, 1):
        for dj in (0, 1):
            h = perm[perm[(i0 + di) & 255] + ((j0 + dj) & 255)] & 7
            (a0, a1), (b0, b1) = _psi(pts[:, 0] - i0 - di), _psi(pts[:, 1] - j0 - dj)
            total = total + gx[h] * a1 * b0 + gy[h] * a0 * b1
    assert np.abs(total - Z.pnoise(pts)).max() <= 2e-6  # measured 1e-6: pnoise's float32
    t = np.linspace(-2.5, 2.5, 1001)
    for kernel in KERNELS:  # no blur: ψ itself
        got = BN.pnoise_psi(t, 0.0, kernel)
        assert all(np.abs(g - e).max() <= 1e-12 for g, e in zip(got, _psi(t)))


@pytest.mark.parametrize("kernel", KERNELS)
def test_pnoise_psi_matches_1d_quadrature(kernel):
    """ψ̂k = ψk ∗ K in closed form, every |t| < 2.5, widths up to twice the cap."""
    t = np.linspace(-2.5, 2.5, 301)
    cap = BN.PNOISE_CAP[kernel]
    for s in (1e-3, 0.01, 0.1, 0.2, cap / 2, cap, 2 * cap):
        e, wq = _kernel_nodes(t, s, kernel)
        want = [(wq * f).sum(1) for f in _psi(e)]
        got = BN.pnoise_psi(t, s, kernel)
        assert max(np.abs(g - w).max() for g, w in zip(got, want)) <= 1e-10, s


def _pnoise_width_cases(kernel):
    cap = BN.PNOISE_CAP[kernel]
    return [(1e-3, 1e-3), (0.01, 0.05), (0.1, 0.1), (0.2, 0.02), (1e-3, cap), (cap, 0.05),
            (cap / 2, cap), (cap, cap)]


@pytest.mark.parametrize("kernel", KERNELS)
def test_pnoise_rule_matches_brute_force(kernel):
    """Up to the cap, anisotropic included: the float64 reference within float32 rounding of
    the brute force's pnoise (Gaussian: + the dropped corners, ≤ 9e-6 at σ = 0.3), the rule
    (float32 result) within 1e-4."""
    pts = _pnoise_points(40, 13)
    root = _rule("pnoise", kernel)
    bound = 2e-5 if kernel == "gauss" else 1e-6  # measured 9e-6 (Gaussian at the cap), 2e-7
    for ss, st in _pnoise_width_cases(kernel):
        exact = _brute_kernel(pts, ss, st, kernel)
        w = np.tile([ss, st], (len(pts), 1))
        assert np.abs(BN.pnoise_bl(pts, w, kernel) - exact).max() <= bound, (ss, st)
        got = evaluate_ir(root, {"p": pts.astype(np.float32), "w": w.astype(np.float32)})
        assert np.abs(got - exact).max() <= 1e-4, (ss, st)


def test_pnoise_rule_limits():
    """w → 0: pnoise itself; w → ∞: the mean 0; continuous at the cap."""
    pts = _points(4096, 50.0, 6)
    for kernel in KERNELS:
        root = _rule("pnoise", kernel)
        got = evaluate_ir(root, {"p": pts, "w": np.zeros_like(pts)})
        assert np.array_equal(got, Z.pnoise(pts))
        for w in (1e-6, 1e-4):
            got = evaluate_ir(root, {"p": pts, "w": np.full_like(pts, w)})
            assert np.abs(got - Z.pnoise(pts)).max() <= 2e-6, (kernel, w)
        for w in ([1e3, 1e3], [np.inf, 0.1], [0.1, np.inf]):
            assert np.abs(BN.pnoise_bl(pts, np.tile(w, (len(pts), 1)), kernel)).max() <= 1e-6
        cap = BN.PNOISE_CAP[kernel]
        at = BN.pnoise_bl(pts, np.full(pts.shape, cap), kernel)
        above = BN.pnoise_bl(pts, np.full(pts.shape, cap * (1 + 1e-6)), kernel)
        assert np.abs(at - above).max() <= 1e-5


@pytest.mark.parametrize("kernel", KERNELS)
def test_pnoise_beyond_the_cap_is_closer_than_the_mean(kernel):
    """Beyond the cap (σ clamped, attenuated per axis) the rule is approximate; measured RMSE
    against the exact blur (module docstring): it stays below the filtered noise's own
    deviation from the mean 0, by far where one axis exceeds the cap."""
    pts = _pnoise_points(150, 14)
    cap = BN.PNOISE_CAP[kernel]
    for ss, st, ratio in ((1.25 * cap, 1.25 * cap, 0.7), (2 * cap, 0.1 * cap, 0.8)):
        exact = _brute_kernel(pts, ss, st, kernel)
        got = BN.pnoise_bl(pts, np.tile([ss, st], (len(pts), 1)), kernel)
        assert _rms(got - exact) < ratio * _rms(exact), (ss, st, _rms(got - exact), _rms(exact))


def _rms(d):
    return float(np.sqrt(np.mean(d ** 2)))


@functools.lru_cache(maxsize=1)
def _pnoise_lanes_case():
    """Points near the origin and far out; widths log-uniform from 1e-4 to 3 caps per axis
    (independently per point and axis, so the lanes of one vector mix branches), then rows
    with no blur, no blur on one axis, sub-threshold, infinite and huge widths."""
    rng = np.random.default_rng(15)
    n = 4096
    uv = np.concatenate([rng.uniform(-40, 40, (n // 2, 2)),
                         rng.uniform(-3e4, 3e4, (n // 2, 2))]).astype(np.float32)
    sigma = np.exp(rng.uniform(np.log(1e-4), np.log(1.8), uv.shape)).astype(np.float32)
    sigma[:32] = 0.0
    sigma[32:64, 0] = 0.0
    sigma[64:96] = 5e-8
    sigma[96:112, 1] = np.inf
    sigma[112:128] = 1e6
    return uv, sigma


@pytest.mark.parametrize("lanes", [1, 16])
def test_pnoise_rule_opencl_matches_numpy(lanes):
    uv, sigma = _pnoise_lanes_case()
    root = from_source("float shade(vec2 uv) { return pnoise(uv); }").root
    for kernel in KERNELS:
        bl = bandlimit(root, "all", kernel).root
        got = ShaderProgram(bl, lanes=lanes).evaluate({"uv": uv, "sigma": sigma}).reshape(-1)
        assert np.abs(got - BN.pnoise_bl(uv, sigma, kernel)).max() <= 1e-5, kernel  # measured 2e-6
        plain = ShaderProgram(root, lanes=lanes).evaluate({"uv": uv[:32]}).reshape(-1)
        assert np.array_equal(got[:32], plain)  # no blur: clbl_pnoise's own operations


@pytest.mark.parametrize("kernel", KERNELS)
def test_glsl_pnoise_rule_matches_numpy(kernel):
    src = "vec3 shade(vec2 uv) { return vec3(pnoise(uv), pnoise(uv.yx), 0.0); }"
    root = bandlimit(from_source(src).root, "all", kernel).root
    got, uv = _gl_render(root)  # footprint σ = pixel index / 128 per axis, from 0 to 1
    sigma = (uv + np.float32(8)) * np.float32(0.0625)
    assert np.abs(got[:, 0] - BN.pnoise_bl(uv, sigma, kernel)).max() <= 1e-5  # measured 1.2e-6
    assert np.abs(got[:, 1] - BN.pnoise_bl(uv[:, ::-1], sigma[:, ::-1], kernel)).max() <= 1e-5


def test_pnoise_rule_sources_are_included_only_when_used():
    from clbl.codegen.opencl import noise_files, program_source

    # fract of a sum of two atoms is no piecewise subprogram: it keeps the fract primitive
    plain = from_source("vec3 shade(vec2 uv) { return vec3(pnoise(uv), fract(uv.x + uv.y), 0.0); }").root
    gabor = from_source("float shade(vec2 uv) { return gabor(uv, 1.0, 0.5); }").root
    bl = bandlimit(plain, "all", "tent").root
    # plain pnoise is the device library's on OpenCL too (bench/noise_library.py)
    assert noise_files(plain) == [] and "laneu clbl_perm_bytes_at(lanei i)" in program_source(plain, 1)
    assert noise_files(bandlimit(gabor, "all", "gauss").root) == ["noise.cl"]
    assert noise_files(bl) == ["noise.cl", "bl_pnoise.cl"]
    assert "CLBL_BL_PNOISE_CL" not in program_source(plain, lanes=1)
    assert program_source(bl, lanes=1).count("#define CLBL_BL_PNOISE_CL") == 1
    assert "clbl_bl_pnoise_tent" not in library(plain) and "clbl_pnoise(" in library(plain)
    # the library functions each once, callees (erfc, for the Gaussian tails) before callers
    text = library(bandlimit(plain, "all", "gauss").root)
    assert text.count("float clbl_erfc(float x)") == 1 and text.count("float clbl_bl_fract_gauss(") == 1
    assert text.index("float clbl_erfc(float x)") < text.index("float clbl_bl_pnoise_gauss(")
    assert text.count("const uint clbl_perm_bytes[64]") == 1


def test_noise_derivatives_are_finite_differences():
    src = "float shade(vec2 uv) { return pnoise(uv * 3.0) + gabor(uv, 1.5, uv.x); }"
    root = from_source(src).root
    ds, dt = Derivative()(root)
    uv = _points(512, 5.0, 7)
    h = np.float32(1e-2)

    def f(q):
        return evaluate_ir(root, {"uv": q})

    for d, e in ((ds, [h, 0]), (dt, [0, h])):
        e = np.float32(e)
        numeric = (f(uv + e).astype(np.float64) - f(uv - e)) / (2 * h)
        got = evaluate_ir(d, {"uv": uv})
        assert np.median(np.abs(got - numeric) / (1 + np.abs(numeric))) < 0.05


@pytest.mark.parametrize("kernel", KERNELS)
def test_exported_noise_validates_as_330_and_es_300(kernel):
    from clbl.export.forms import export_all
    from clbl.export.validate import check_all

    root = bandlimit(_shader().root, "all", kernel).root
    assert len(check_all(export_all(root, header="noise"))) == 6
    assert len(check_all(export_all(_shader().root, header="noise"))) == 6


def test_search_path_handles_vec2_widths():
    from clbl.bandlimit.transform import dataflow_coefficients, specialize, switchable

    root = _shader().root
    sw = switchable(root, "gauss")
    assert len(sw.sites) == 4 and sw.param_count == 4 + 4 * 6  # 3 coefficients × 2 axes
    coefficients = dataflow_coefficients(root, sw)
    uv = _points(1024, 20.0, 8)
    inputs = {"uv": uv, "sigma": np.full_like(uv, 0.07)}
    genome = [1, 0, 1, 1]
    want = evaluate_ir(bandlimit(root, [s for s, g in zip(sw.sites, genome) if g], "gauss").root, inputs)
    switched = evaluate_ir(sw.root, inputs, sw.params(genome, coefficients[len(sw.sites):]))
    assert np.abs(switched - want).max() <= 1e-5
    final = specialize(root, genome, sw, coefficients, "gauss")
    assert np.abs(evaluate_ir(final.root, inputs) - want).max() <= 1e-5
    program = ShaderProgram(final.root, lanes=1)
    assert np.abs(program.evaluate(inputs) - want).max() <= 1e-4
