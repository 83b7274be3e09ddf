"""The band-limiting rule table and the whole-shader transform.

Rule-level quadrature: every entry of ``RULES`` (parametrized over the table
itself, with a case required per entry) is applied to an input x with width w
and compared against brute-force convolution of the builtin's numpy reference
with the variance-matched kernel.  Transform-level: structure, width models,
OpenCL against the IR evaluator, the w → 0 limit, and linear cost on a deep
shared DAG.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from clbl.bandlimit.widths import CHOICES as WIDTH_CHOICES
from clbl import builtins as bi
from clbl.bandlimit.primitives import KERNELS
from clbl.bandlimit.rules import RULES, Options
from clbl.bandlimit.transform import bandlimit, candidates, live_sites
from clbl.bandlimit.widths import Dataflow
from clbl.codegen.opencl import shade_function
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.ir.mapper import walk
from clbl.render import ShaderProgram
from clbl.shader import from_source, load

# Rule -> (constant arguments around x, reference f(x)); x is always the varying one.
CASES = {
    "abs": ((), np.abs), "sign": ((), np.sign), "floor": ((), np.floor),
    "ceil": ((), np.ceil), "trunc": ((), np.trunc), "fract": ((), lambda x: x - np.floor(x)),
    "round": ((), np.rint),
    "mod": (("x", 0.7), lambda x: x - 0.7 * np.floor(x / 0.7)),
    "min": (("x", 0.3), lambda x: np.minimum(x, 0.3)),
    "max": (("x", -0.4), lambda x: np.maximum(x, -0.4)),
    "clamp": (("x", -0.2, 0.7), lambda x: np.clip(x, -0.2, 0.7)),
    "saturate": ((), lambda x: np.clip(x, 0, 1)),
    "step": ((0.25, "x"), lambda x: (x >= 0.25).astype(float)),
    "smoothstep": ((-0.3, 0.8, "x"), lambda x: bi._smoothstep(-0.3, 0.8, x)),
    "sin": ((), np.sin), "cos": ((), np.cos), "exp": ((), np.exp),
    "sq": ((), lambda x: x * x),
}
WIDTHS = (1e-3, 0.01, 0.05, 0.2, 0.6, 2.0)
# Rules whose width argument is a vec2 (noise): their quadrature tests are 2-D convolutions
# and live in tests/test_noise.py (test_gabor_rule_matches_brute_force, test_pnoise_rule_*).
NOISE_RULES = {"pnoise", "gabor"}


def test_every_rule_has_a_quadrature_case():
    assert set(CASES) | NOISE_RULES == set(RULES)
    assert not set(CASES) & NOISE_RULES


def test_rules_cover_the_candidate_builtins():
    candidates_declared = {b.name for b in bi.BUILTINS.values() if b.candidate}
    assert set(RULES) == candidates_declared | {"sq"}


def _kernel_samples(kernel: str, n: int = 20000):
    """Midpoint-rule nodes and weights of the unit-variance kernel on its support."""
    half = {"gauss": 8.0, "box": np.sqrt(3), "tent": np.sqrt(6)}[kernel]
    h = 2 * half / n
    e = -half + (np.arange(n) + 0.5) * h
    k = {"gauss": np.exp(-e * e / 2), "box": np.ones(n), "tent": 1 - np.abs(e) / half}[kernel]
    return e, k / k.sum()


def _brute(f, x, w, kernel):
    e, wts = _kernel_samples(kernel)
    return (f(x[:, None] - w * e[None, :]) * wts[None, :]).sum(axis=1)


def _rule_ir(name, kernel):
    consts, _ = CASES[name]
    x, w = N.Input("x", "float"), N.Input("w", "float")
    args = tuple(x if c == "x" else N.Const(float(c), "float") for c in consts) or (x,)
    rule = RULES[name]
    g = rule.argument(args)
    # the width the rule receives is that of its argument g, affine in x
    slope = float(evaluate_ir(g, {"x": np.array([1.0]), "w": np.zeros(1)})[0] -
                  evaluate_ir(g, {"x": np.array([0.0]), "w": np.zeros(1)})[0]) if not (
        isinstance(g, N.Input)) else 1.0
    return rule.apply(args, N.Op("mul", (w, N.Const(abs(slope), "float")), "float"), Options(kernel))


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", sorted(set(RULES) - NOISE_RULES))
def test_rule_matches_brute_force_convolution(name, kernel):
    _, f = CASES[name]
    root = _rule_ir(name, kernel)
    x = np.linspace(-2.3, 2.3, 173)
    worst = 0.0
    for w in WIDTHS:
        got = evaluate_ir(root, {"x": x.astype(np.float32), "w": np.full(x.size, w, np.float32)})
        want = _brute(f, x, w, kernel)
        # a jump of f is resolved to 1/20000 of the kernel support (< 2e-4 of the jump)
        scale = np.maximum(1.0, np.abs(want)) if name in ("exp", "sq") else 1.0
        worst = max(worst, float(np.max(np.abs(got - want) / scale)))
    assert worst <= 1e-3, worst


PERIODIC = {  # spellings of periodic patterns, and the function of s each computes
    "step(c, fract s)": ("step(0.1, fract(uv.s))", lambda v: (v - np.floor(v) >= 0.1) * 1.0),
    "step(fract s, c)": ("step(fract(uv.s), 0.1)", lambda v: (v - np.floor(v) <= 0.1) * 1.0),
    "fract(2s) < 0.3": ("fract(2.0 * uv.s) < 0.3 ? 1.0 : 0.0",
                        lambda v: (2 * v - np.floor(2 * v) < 0.3) * 1.0),
    "smoothstep of fract": ("smoothstep(0.2, 0.7, fract(uv.s))",
                            lambda v: bi._smoothstep(0.2, 0.7, v - np.floor(v))),
    "ring band": ("smoothstep(0.0, 0.35, fract(uv.s)) * (1.0 - smoothstep(0.65, 1.0, fract(uv.s)))",
                  lambda v: bi._smoothstep(0.0, 0.35, v - np.floor(v)) *
                  (1 - bi._smoothstep(0.65, 1.0, v - np.floor(v)))),
}


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", PERIODIC)
def test_periodic_patterns_are_exact_through_the_transform(name, kernel):
    # the whole pattern is one piecewise subprogram of uv.s, replaced by its exact blur at
    # every footprint (no cap): the transform of a shader against quadrature of the shader
    body, f = PERIODIC[name]
    shader = from_source(f"float shade(vec2 uv) {{ return {body}; }}")
    bl = bandlimit(shader.root, "all", kernel)
    assert [k for k in candidates(shader.root).values() if k == "piecewise"] == ["piecewise"]
    xs = np.linspace(-2.3, 2.3, 173)
    uv = np.stack([xs, np.zeros_like(xs)], 1).astype(np.float32)
    for width in (1e-3, 0.01, 0.05, 0.2, 0.41, 0.6, 2.0):
        sigma = np.stack([np.full(xs.size, width), np.zeros(xs.size)], 1).astype(np.float32)
        got = evaluate_ir(bl.root, {"uv": uv, "sigma": sigma})
        assert np.abs(got - _brute(f, xs, width, kernel)).max() <= 1e-3, width


def test_zero_width_recovers_the_function():
    shader = load("shaders/circles1.glsl")
    bl = bandlimit(shader.root, "all", "box")
    uv = (np.random.default_rng(1).uniform(-3, 3, (2000, 2))).astype(np.float32)
    got = evaluate_ir(bl.root, {"uv": uv, "sigma": np.zeros((2000, 2), np.float32)})
    want = evaluate_ir(shader.root, {"uv": uv})
    assert np.mean(np.abs(got - want) < 1e-5) > 0.999


def test_large_width_tends_to_the_mean():
    shader = load("shaders/checker.glsl")
    bl = bandlimit(shader.root, "all", "gauss")
    uv = np.random.default_rng(2).uniform(-3, 3, (500, 2)).astype(np.float32)
    for cross_term in (0.0, 90.0):  # (axis-aligned, and an ellipse along a diagonal)
        got = evaluate_ir(bl.root, {"uv": uv, "sigma": np.full((500, 2), 10.0, np.float32),
                                    "sigma_st": np.full(500, cross_term, np.float32)})
        np.testing.assert_allclose(got, 0.5, atol=1e-3)


def test_replace_none_is_the_identity_and_unknown_ids_are_errors():
    shader = load("shaders/checker.glsl")
    assert bandlimit(shader.root, "none", "gauss").root is shader.root
    with pytest.raises(ValueError, match="candidates: 4 .piecewise."):
        bandlimit(shader.root, [7], "gauss")
    assert bandlimit(shader.root, [0, 2], "gauss").replaced == (0, 2)  # inner nodes, by explicit ids


def test_kernel_and_replaced_sites_reach_the_primitives():
    shader = load("shaders/checker.glsl")
    bl = bandlimit(shader.root, [0, 2], "tent")
    prims = [e.prim for e in walk(bl.root) if isinstance(e, N.BLCall)]
    assert prims == ["fract_tent", "fract_tent"]
    assert bl.replaced == (0, 2)


def test_candidates_include_squares_and_branch_comparisons():
    shader = from_source("""
        float shade(vec2 uv) {
            float r = uv.x * uv.x;
            if (r > 0.25) return 1.0;
            return uv.y > 0.5 ? 0.2 : 0.8;
        }""")
    # both branches are steps of x and y: the whole shader is one exact piecewise subprogram
    # (of atoms without candidates), the one candidate; its inner nodes stay replaceable by id
    assert list(candidates(shader.root).values()) == ["piecewise"]
    assert sorted(candidates(shader.root, inner=True).values()) == ["cmp", "cmp", "piecewise",
                                                                    "sq"]
    bl = bandlimit(shader.root, "all", "gauss")
    # blends, not branches: the blur keeps no select on one of the shader's comparisons (the
    # exact blur's own selects pick pieces by constant breakpoints); the shader as written is
    # what it falls back to where the footprint is 0 (transform.faithful)
    # (inside the guard that falls back to the shader where a value is not finite)
    assert isinstance(bl.root, N.Guard) and bl.root.fallback is shader.root
    assert isinstance(bl.root.value, N.Select) and bl.root.value.otherwise == shader.root.body
    assert not any(isinstance(e, N.Select) and getattr(e.cond, "site", None) is not None
                   for e in walk(bl.root.value.then))
    assert any(isinstance(e, N.Select) and getattr(e.cond, "site", None) is not None
               for e in walk(bl.root.value.otherwise))


def test_linear_widths_are_kernel_parameters():
    shader = load("shaders/circles1.glsl")
    bl = bandlimit(shader.root, "all", "gauss", widths="linear")
    # ss² + tt², a piecewise subprogram of the two atoms uv.s and uv.t (its fracts and squares
    # are inside it), and the step: 3 coefficients per width
    assert candidates(shader.root) == {4: "cmp", 5: "piecewise"}
    assert bl.param_count == 3 * 3
    params = {e.index for e in walk(bl.root) if isinstance(e, N.Param)}
    assert params == set(range(9))


def test_dataflow_widths_follow_the_paper():
    shader = from_source("float shade(vec2 uv) { return fract(10.0 * uv.s + uv.t); }")
    call = next(e for e in walk(shader.root) if isinstance(e, N.Call))
    w = Dataflow().width(0, call.args[0])
    sigma = np.array([[0.01, 0.02]], np.float32)
    got = evaluate_ir(w, {"sigma": sigma, "uv": np.zeros((1, 2), np.float32)})
    np.testing.assert_allclose(got, [10 * 0.01 + 0.02], rtol=1e-6)  # sums add, constants scale


@functools.lru_cache(maxsize=None)
def _bl_program(name, kernel, widths):
    shader = load(f"shaders/{name}.glsl")
    bl = bandlimit(shader.root, "all", kernel, widths)
    return bl, ShaderProgram(bl.root)


@pytest.mark.parametrize("widths", WIDTH_CHOICES)
@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("name", ["checker", "circles1", "pulse", "ridges"])
def test_opencl_matches_ir_evaluator(name, kernel, widths):
    bl, program = _bl_program(name, kernel, widths)
    rng = np.random.default_rng(3)
    n = 4096
    sigma = rng.uniform(0, 0.3, (n, 2)).astype(np.float32) ** 2
    inputs = {"uv": rng.uniform(-5, 5, (n, 2)).astype(np.float32), "sigma": sigma,
              # a covariance's cross term: |Σ_st| ≤ σ_s σ_t
              "sigma_st": rng.uniform(-1, 1, n).astype(np.float32) * sigma[:, 0] * sigma[:, 1]}
    got = program.evaluate(inputs)
    want = evaluate_ir(bl.root, inputs)
    np.testing.assert_allclose(got, want, atol=2e-4, rtol=1e-4)


def _deep(levels: int) -> str:
    return f"""
        float shade(vec2 uv) {{
            float a = 0.5 + 0.1 * fract(uv.x * 3.0);
            float b = 0.5 - 0.1 * abs(uv.y);
            float x = uv.x;
            for (int i = 0; i < {levels}; i++) {{ x = a * fract(x) + b * x; }}
            return fract(x);
        }}"""


@pytest.mark.parametrize("widths", WIDTH_CHOICES)
def test_deep_shared_dag_stays_linear(widths):
    # (loops of these counts unroll: clbl.ir.elaborate.UNROLL_LIMITS)
    sizes = []
    for levels in (16, 32, 48):
        shader = from_source(_deep(levels))
        bl = bandlimit(shader.root, "all", "box", widths)
        sizes.append(len(shade_function(bl.root)))
        hash(bl.root)
    # each 16 more levels add the same amount of code (a fixed part aside): a sharing bug that
    # re-walks the DAG per use is exponential
    assert 0.8 < (sizes[2] - sizes[1]) / (sizes[1] - sizes[0]) < 1.25, sizes


@pytest.mark.parametrize("widths", WIDTH_CHOICES)
def test_a_loop_too_long_to_unroll_costs_the_same_code_at_any_count(widths):
    """Past UNROLL_LIMITS[0] iterations the loop stays a loop: the band-limited shader's code
    does not grow with the count (it printed 4,000 lines for 4,096 iterations unrolled)."""
    sizes = [len(shade_function(bandlimit(from_source(_deep(levels)).root, "all", "box",
                                          widths).root)) for levels in (100, 1000)]
    assert abs(sizes[1] - sizes[0]) <= 8, sizes  # (the count's digits, temporaries' names)


def test_sites_inside_a_replaced_piecewise_subprogram_are_subsumed():
    # checker's floors (0-3) lie inside the piecewise subprogram 4: with it replaced they do
    # nothing, and the band-limited shader is the same without them
    shader = load("shaders/checker.glsl")
    assert candidates(shader.root)[4] == "piecewise"
    assert live_sites(shader.root, [0, 2, 4]) == [4]
    assert live_sites(shader.root, [0, 2]) == [0, 2]
    assert bandlimit(shader.root, [0, 2, 4], "gauss").root == bandlimit(shader.root, [4], "gauss").root


ATOMIZED = {  # spellings of one univariate function of a sum of two noises (no single atom)
    "smoothstep": ["return smoothstep(0.2, 0.6, n);",
                   "float t = clamp((n - 0.2) / 0.4, 0.0, 1.0); return t * t * (3.0 - 2.0 * t);"],
    "saturate": ["return saturate(n);", "return min(max(n, 0.0), 1.0);",
                 "return n < 0.0 ? 0.0 : n > 1.0 ? 1.0 : n;"],
}


@pytest.mark.parametrize("name", ATOMIZED)
def test_a_function_of_a_sum_of_atoms_takes_the_sum_as_its_atom(name):
    noise = "float n = 0.5 + 0.5 * pnoise(uv * 3.0) + 0.25 * pnoise(uv * 7.0);"
    roots = [bandlimit(from_source(f"float shade(vec2 uv) {{ {noise} {body} }}").root, "all",
                       "tent").root for body in ATOMIZED[name]]
    rng = np.random.default_rng(4)
    inputs = {"uv": rng.uniform(-3, 3, (2048, 2)).astype(np.float32),
              "sigma": rng.uniform(0, 0.3, (2048, 2)).astype(np.float32) ** 2}
    want = evaluate_ir(roots[0], inputs)
    for root in roots[1:]:
        np.testing.assert_allclose(evaluate_ir(root, inputs), want, atol=2e-6)


def test_gradient_widths_of_a_cross_with_a_constant_vector_build():
    """The derivative of cross(v, c) with c constant was cross(dv, 0) with a scalar 0, which
    lowering cannot index (found by the pipeline fuzz); zero terms are now dropped and
    scalar arguments of geometric builtins broadcast."""
    from clbl.render import ShaderProgram
    from clbl.shader import from_source

    src = ("float shade(vec2 uv) { vec3 c = cross(vec3(uv, 1.0), vec3(0.0, 0.0, 1.0));\n"
           "    return step(0.5, fract(c.x * 4.0 + c.y)); }\n")
    shader = from_source(src, "cross.glsl")
    program = ShaderProgram(bandlimit(shader.root, "all", "tent", "gradient").root)
    uv = np.array([[0.1, 0.2], [0.3, 0.05]], np.float32)
    sigma = np.zeros((2, 2), np.float32)  # zero footprint: the shader itself
    # cross((s, t, 1), (0, 0, 1)) = (t, -s, 0): step(0.5, fract(4t - s))
    want = (np.mod(4 * uv[:, 1] - uv[:, 0], 1.0) >= 0.5).astype(np.float32)
    np.testing.assert_allclose(program.evaluate({"uv": uv, "sigma": sigma}), want)


def test_gradient_widths_of_a_linear_form_take_the_whole_footprint_covariance():
    """w = sqrt(aᵀΣa) for g = a·s + b·t: the diagonal alone (σ_s, σ_t) gives a rotated
    view's stripes along s + t the width of an axis-aligned ellipse, up to √2 off."""
    from clbl.bandlimit.widths import Gradient

    g = from_source("float shade(vec2 uv) { return fract(3.0 * uv.s - 2.0 * uv.t); }").root
    arg = next(e for e in walk(g) if isinstance(e, N.Call) and e.fn == "fract").args[0]
    rng = np.random.default_rng(3)
    n = 256
    ss, st = rng.uniform(0.01, 0.3, (2, n)).astype(np.float32)
    rho = rng.uniform(-0.99, 0.99, n).astype(np.float32)
    inputs = {"uv": rng.uniform(-3, 3, (n, 2)).astype(np.float32),
              "sigma": np.stack([ss, st], axis=1), "sigma_st": rho * ss * st}
    w = evaluate_ir(Gradient().width(0, arg), inputs)
    a = np.array([3.0, -2.0])
    want = np.sqrt(a[0] ** 2 * ss ** 2 + 2 * a[0] * a[1] * rho * ss * st + a[1] ** 2 * st ** 2)
    np.testing.assert_allclose(w, want, rtol=1e-5)


def test_rotated_stripes_band_limit_as_well_as_axis_aligned_ones():
    """Stripes along s + t on the paper's rotated views, replace-all with gradient widths:
    1.27x the 16-spp error with the diagonal footprint, as good as stripes along s (0.18x
    against 0.17x, 128² renders) with the covariance.  The numbers are error ratios."""
    from clbl.protocol import Protocol, evaluate
    from clbl.render import ShaderProgram
    from clbl.scene import view_set

    views = list(view_set("paper", 48, 48))
    ratios = {}
    for name, arg in (("diagonal", "uv.s + uv.t"), ("along s", "1.41421 * uv.s")):
        shader = from_source(f"float shade(vec2 uv) {{ return step(0.5, fract(1.5 * ({arg}))); }}")
        bl = ShaderProgram(bandlimit(shader.root, "all", "tent", "gradient").root)
        ev = evaluate(shader, views, Protocol(spp_truth=256, compare_baselines=False),
                      timing=False, variants={"bl": bl})
        ratios[name] = ev.rmse["bl"] / ev.rmse["16spp"]
    assert ratios["diagonal"] < 0.6 and ratios["diagonal"] < 1.6 * ratios["along s"], ratios
