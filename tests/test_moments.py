"""The moments width model (clbl/bandlimit/moments.py): means and variances against Monte Carlo,
as IR through numpy and OpenCL, and what it changes on a composed shader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from clbl.bandlimit.moments import Moments
from clbl.bandlimit.transform import bandlimit
from clbl.ir.evaluate import evaluate_ir
from clbl.shader import from_source

UV = np.array([[0.13, 0.71], [0.52, 0.08], [1.37, -0.45], [-2.21, 0.33]])
SIGMA = (0.02, 0.15, 0.6)

# exact under a Gaussian footprint and independent s and t (what the model assumes)
EXACT = {
    "linear": "return 2.0 * uv.s - 3.0 * uv.t + 1.0;",
    "product": "return uv.s * uv.t;",
    "fract": "return fract(3.0 * uv.s);",
    "step": "return step(0.3, 2.0 * uv.s - uv.t);",
    "saturate": "return saturate(2.0 * uv.s - 0.5);",
    "smoothstep": "return smoothstep(0.2, 0.8, uv.s);",
    "sin": "return sin(4.0 * uv.s);",
    "cos": "return cos(3.0 * uv.t + 1.0);",
    "exp": "return exp(uv.s);",
    "abs": "return abs(uv.s - 0.2);",
    "select": "return uv.s > 0.3 ? 1.0 : 0.25;",
    "max": "return max(uv.s, uv.t);",
    "square": "return uv.s * uv.s;",
    "mod": "return mod(uv.s, 0.7);",
    # clamped domains: piecewise polynomials of one atom, blurred exactly (docs/moments.md)
    "step of saturate": "return step(0.5, saturate(2.0 * uv.s));",
    "square of saturate": "float a = saturate(2.0 * uv.s - 0.3); return a * a;",
    "smoothstep of an interior clamp": "return smoothstep(0.0, 1.0, clamp(3.0 * uv.s, 0.2, 0.8));",
    "cube of saturate": "return pow(saturate(uv.s + 0.4), 3.0);",
    "product of saturates": "return saturate(uv.s) * saturate(uv.t + 0.3);",
}
# first order or distributional assumptions: the variance within a factor
APPROXIMATE = {
    "circle": "vec2 p = fract(uv * 2.0) - 0.5; return dot(p, p);",
    "sqrt": "return sqrt(uv.s * uv.s + 4.0);",
    "square of fract": "float f = fract(uv.s) - 0.5; return f * f;",
    # a smooth function of a clamped value: point masses at the bounds, a truncated normal
    "sqrt of saturate": "return sqrt(saturate(uv.s + 0.4));",
    "exp of a scaled saturate": "return exp(2.0 * saturate(uv.s));",
    "gamma of a clamp": "return pow(clamp(uv.s + 0.5, 0.1, 0.9), 2.2);",
}


def _moments(body: str, sigma: float):
    root = from_source(f"float shade(vec2 uv) {{ {body} }}").root
    m, v = Moments("gauss")(root)
    n = len(UV)
    inputs = {"uv": UV.astype(np.float32), "sigma": np.full((n, 2), sigma, np.float32)}
    mean = np.broadcast_to(evaluate_ir(m, inputs), (n,))
    var = np.broadcast_to(evaluate_ir(v, inputs) if v.ty else 0.0, (n,))
    return root, np.asarray(mean, np.float64), np.asarray(var, np.float64)


def _monte_carlo(root, sigma: float, samples: int = 200_000):
    rng = np.random.default_rng(7)
    means, variances = [], []
    for uv in UV:
        pts = (uv + sigma * rng.standard_normal((samples, 2))).astype(np.float32)
        values = np.asarray(evaluate_ir(root, {"uv": pts}), np.float64)
        means.append(values.mean())
        variances.append(values.var())
    return np.array(means), np.array(variances)


@pytest.mark.parametrize("sigma", SIGMA)
@pytest.mark.parametrize("name", EXACT)
def test_exact_rules_match_monte_carlo(name, sigma):
    root, mean, var = _moments(EXACT[name], sigma)
    mc_mean, mc_var = _monte_carlo(root, sigma)
    scale = np.sqrt(mc_var) + 1e-3
    assert np.all(np.abs(mean - mc_mean) <= 0.01 * scale + 5e-3 * scale + 1e-4), (mean, mc_mean)
    assert np.allclose(var, mc_var, rtol=0.03, atol=1e-4), (var, mc_var)


@pytest.mark.parametrize("sigma", SIGMA)
@pytest.mark.parametrize("name", APPROXIMATE)
def test_approximate_rules_are_close(name, sigma):
    root, mean, var = _moments(APPROXIMATE[name], sigma)
    mc_mean, mc_var = _monte_carlo(root, sigma)
    assert np.allclose(mean, mc_mean, atol=0.02 + 0.05 * np.abs(mc_mean))
    assert np.all(var <= 2.5 * mc_var + 1e-4) and np.all(var >= mc_var / 2.5 - 1e-4), (var, mc_var)


@pytest.mark.parametrize("body", ["return sqrt(saturate(uv.s + 0.4));",
                                  "return exp(2.0 * saturate(uv.s));",
                                  "return 1.0 - exp(-3.0 * clamp(0.5 - uv.s, -0.2, 0.6));"])
def test_a_smooth_function_of_a_clamp_sees_its_point_masses(body):
    """f(clamp(X, a, b)): the masses at the bounds and the truncated normal between. Taking
    the clamped value as normal instead put exp(2·saturate(s))'s mean 0.17 off and sqrt's
    variance 400x too high where all the mass sits at the lower bound."""
    root, mean, var = _moments(body, 0.6)
    mc_mean, mc_var = _monte_carlo(root, 0.6)
    assert np.allclose(mean, mc_mean, atol=0.025 + 0.01 * np.abs(mc_mean)), (mean, mc_mean)
    assert np.allclose(var, mc_var, rtol=0.2, atol=1e-3), (var, mc_var)


def test_spread_of_a_circle_saturates_where_dataflow_grows():
    """The mechanism: the width reaching circles' step is the spread of r² = ss² + tt², a
    piecewise subprogram whose second moment is blurred exactly: bounded once fract has blurred
    to uniform (Var of (U - 1/2)² is 1/180 per axis), where the dataflow width grows with σ."""
    from clbl.bandlimit.widths import Dataflow
    from clbl.ir import nodes as N
    from clbl.ir.mapper import walk

    root = from_source("float shade(vec2 uv) { float ss = fract(10.0 * uv.s) - 0.5;"
                       " float tt = fract(10.0 * uv.t) - 0.5;"
                       " return step(ss * ss + tt * tt, 0.2); }").root
    (r2,) = [e for e in walk(root) if isinstance(e, N.Piecewise)]
    uv = np.array([[0.33, 0.41]] * 2, np.float32)
    moments, dataflow = Moments("tent").width(0, r2), Dataflow().width(0, r2)
    for s in (0.3, 1.0, 3.0):
        inputs = {"uv": uv, "sigma": np.full((2, 2), s, np.float32)}
        w = float(np.asarray(evaluate_ir(moments, inputs)).ravel()[0])
        assert w == pytest.approx(np.sqrt(2 / 180), rel=0.02)
        assert float(np.asarray(evaluate_ir(dataflow, inputs)).ravel()[0]) > 2.5 * s
    _, mean, var = _moments("float ss = fract(10.0 * uv.s) - 0.5; float tt = fract(10.0 * uv.t)"
                            " - 0.5; return ss * ss + tt * tt;", 0.02)
    root = from_source("float shade(vec2 uv) { float ss = fract(10.0 * uv.s) - 0.5; float tt ="
                       " fract(10.0 * uv.t) - 0.5; return ss * ss + tt * tt; }").root
    mc_mean, mc_var = _monte_carlo(root, 0.02)
    assert np.allclose(mean, mc_mean, atol=2e-3) and np.allclose(var, mc_var, rtol=0.05, atol=2e-5)


@pytest.mark.parametrize("kernel", ["gauss", "box", "tent"])
def test_moments_shader_renders_as_its_ir_and_is_finite(kernel):
    from clbl.render import ShaderProgram

    src = ("float shade(vec2 uv) { vec2 p = fract(uv * 3.0) - 0.5; float r = dot(p, p);"
           " float n = pnoise(uv * 4.0); return smoothstep(0.05, 0.2, r) * step(0.0, n)"
           " + 0.3 * saturate(sin(uv.s * 9.0)) + 0.1 * sqrt(clamp(uv.t, 0.1, 0.7))"
           " + 0.1 * exp(-2.0 * saturate(uv.s)); }")
    bl = bandlimit(from_source(src).root, "all", kernel, "moments")
    rng = np.random.default_rng(2)
    inputs = {"uv": rng.uniform(-4, 4, (4096, 2)).astype(np.float32),
              "sigma": rng.uniform(0, 0.6, (4096, 2)).astype(np.float32) ** 2}
    got = ShaderProgram(bl.root).evaluate(inputs)
    want = evaluate_ir(bl.root, inputs)
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, want, atol=3e-4, rtol=1e-4)


def test_search_chooses_the_width_model_per_node():
    """search.widths [dataflow, moments]: a second bit per candidate picks each replaced node's
    model; circles1's 2 candidates give 3² distinct genomes, all enumerated, so the search is
    never worse than from dataflow alone."""
    from clbl.ga.presets import preset
    from clbl.ga.search import run_search
    from clbl.shader import load

    shader = load("shaders/circles1.glsl")
    runs = {w: run_search(shader, preset("quick"), widths=w, size=32, show_progress=False,
                          width_choice="node")
            for w in (("dataflow",), ("dataflow", "moments"))}
    both, alone = runs[("dataflow", "moments")], runs[("dataflow",)]
    assert both.train_error["searched"] <= alone.train_error["searched"] + 1e-9
    assert both.stats["widths"] == ["dataflow", "moments"]
    assert both.stats["distinct_genomes"] == 9 and len(both.genome) == 4
    assert set(both.stats["width_models"]) == {str(s) for s in both.chosen}
    assert set(both.stats["width_models"].values()) <= {"dataflow", "moments"}
    # four coefficients per component (the moments term), three without
    assert all(len(c) % 4 == 0 for c in both.coefficients.values())
    assert all(len(c) % 3 == 0 for c in alone.coefficients.values())
    # a node fitted under one model keeps the other model's terms at their start (zero)
    for site, model in both.stats["width_models"].items():
        block = np.reshape(both.coefficients[int(site)], (-1, 4))
        if model == "dataflow":
            assert np.all(block[:, 3] == 0)
        else:
            assert np.all(block[:, 1:3] == 0)


@pytest.fixture(scope="module")
def mixed():
    from clbl.ga.population import PopulationEvaluator
    from clbl.scene import view_set
    from clbl.shader import load

    shader = load("shaders/circles1.glsl")
    views = list(view_set("paper", 32, 32))
    return shader, views, PopulationEvaluator(shader, views, "tent", stride=2,
                                              widths=("dataflow", "moments"), choice="node")


def test_model_bits_and_their_canonical_genomes(mixed):
    _, _, ev = mixed
    n = ev.size
    assert ev.genome_length == 2 * n
    count, every = ev.space()
    genomes = every()
    assert count == 3 ** n == len(set(genomes))
    assert all(ev.canonical(g) == g for g in genomes)
    # a model bit of a node left alone changes nothing
    g = (False,) * n + (True,) * n
    assert ev.canonical(g) == (False,) * (2 * n) and ev.models(g) == {}
    g = (True,) * n + (False, True) + (False,) * (n - 2)
    assert ev.models(g) == {ev.sw.sites[0]: "dataflow", ev.sw.sites[1]: "moments"}
    before = ev.evaluations
    errors = ev.genome_errors([g, g[:n] + (False, True) + (True,) * (n - 2), g])
    assert errors[0] == errors[2] and ev.evaluations == before + 1 + (n > 2)


def test_a_mixed_genome_scores_as_its_specialized_shader(mixed):
    """The population kernel at a genome's start (one node dataflow, one moments) renders the
    shader that specialize() exports; each node's free coefficients are its model's terms."""
    from clbl.bandlimit.transform import specialize
    from clbl.ga.population import _row_errors
    from clbl.render import ShaderProgram

    shader, views, ev = mixed
    genome = (True, True, False, True)
    x = ev.start(genome)
    final = specialize(shader.root, ev.replaced(genome), ev.sw, x, "tent")
    image = np.clip(ShaderProgram(final.root).render_1spp(views, ev.settings), 0, 1)
    sub = image.reshape(len(views), -1, image.shape[-1])[:, ev.pixels]
    want = _row_errors(sub[None], ev.reference, ev.bands)[0]  # (the RMS over octaves)
    assert ev.genome_errors([genome])[0] == pytest.approx(want, rel=1e-4, abs=1e-6)
    free = ev.free(genome)
    first, second = ev.sw.sites
    terms = {s: sorted((i - ev.sw.slots[s]) % 4 for i in free
                       if ev.sw.slots[s] <= i < ev.sw.slots[s] + ev.sw.sizes[s])
             for s in ev.sw.sites}
    # (no constant term: a fitted width is 0 where the footprint is, docs/method.md)
    assert set(terms[first]) == {1, 2} and set(terms[second]) == {3}


def test_zero_moments_terms_leave_no_moments_code():
    """fitted() folds zero coefficients: a node whose moments scale is 0 is the stride-3
    dataflow shader exactly, so exporting a dataflow node computes no mean–variance chain."""
    from clbl.bandlimit.transform import candidates, coefficient_count, fitted
    from clbl.shader import load

    root = load("shaders/circles2.glsl").root
    sites = sorted(candidates(root))
    three = {s: [0.01 * (i + 1), 0.5, 0.25] * (coefficient_count(root, s) // 3)
             for i, s in enumerate(sites)}
    four = {s: [v for k in range(0, len(b), 3) for v in b[k:k + 3] + [0.0]]
            for s, b in three.items()}
    assert fitted(root, sites, "tent", four, scaled=("moments",)).root == \
        fitted(root, sites, "tent", three).root


@pytest.mark.parametrize("shader, widths", [("circles1", "dataflow,moments"),
                                            ("wood", "dataflow,moments,gradient")])
def test_cli_search_with_moments_exports(tmp_path, shader, widths):
    """A search with a choice of width models reloads (four or five coefficients per
    component) as the very shader it evaluated, and exports."""
    from click.testing import CliRunner

    from clbl.cli import main
    from clbl.experiments.results import load_result
    from clbl.io import read_image
    from clbl.protocol import Protocol
    from clbl.render import ShaderProgram
    from clbl.scene import view_set

    out = tmp_path / "run"
    r = CliRunner().invoke(main, ["search", f"shaders/{shader}.glsl", "--size", "32",
                                  "--widths", widths, "-o", str(out)])
    assert r.exit_code == 0, r.output
    import json

    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["search_widths"] == widths.split(",")
    view = view_set("paper", 32, 32)[0]
    again = ShaderProgram(load_result(out).root).render_1spp([view], Protocol().bl_settings)[0]
    saved = read_image(out / "training" / view.name.replace("/", "_") / "bl.exr")
    np.testing.assert_allclose(again, saved.reshape(again.shape), atol=1e-6)
    r = CliRunner().invoke(main, ["export", str(out), "-o", str(tmp_path / "glsl")])
    assert r.exit_code == 0, r.output
    metrics["search_widths"] = "moments"  # not a list: a clear error, not a traceback
    (out / "metrics.json").write_text(json.dumps(metrics))
    r = CliRunner().invoke(main, ["export", str(out), "-o", str(tmp_path / "glsl2")])
    assert r.exit_code != 0 and "search_widths" in r.output and "Traceback" not in r.output


@pytest.mark.parametrize("widths, message", [("[moments, moments]", "repeat"),
                                             ("[fancy]", "width model"), ("[]", "at least")])
def test_config_search_widths_errors_name_the_key(tmp_path, widths, message):
    from clbl.experiments.config import ConfigError, load_experiment

    cfg = tmp_path / "e.yaml"
    cfg.write_text(f"shader: {Path('shaders/step.glsl').resolve()}\nsearch:\n"
                   f"  widths: {widths}\n")
    with pytest.raises(ConfigError) as err:
        load_experiment(cfg)
    assert "widths" in str(err.value) and message in str(err.value) and ":3" in str(err.value)


def test_three_width_models_take_two_bits_per_node():
    """search.widths [dataflow, moments, gradient]: ⌈log2 3⌉ = 2 model bits per candidate; the
    unused code 3 means the first model; a gradient node fits only its gradient scale."""
    from clbl.ga.population import PopulationEvaluator
    from clbl.scene import view_set
    from clbl.shader import load

    shader = load("shaders/circles1.glsl")
    ev = PopulationEvaluator(shader, list(view_set("paper", 16, 16)), "tent", stride=2,
                             widths=("dataflow", "moments", "gradient"), choice="node")
    n = ev.size
    assert ev.genome_length == 3 * n and ev.sw.scaled == ("moments", "gradient")
    count, every = ev.space()
    genomes = every()
    assert count == 4 ** n == len(set(genomes)) and all(ev.canonical(g) == g for g in genomes)
    code = {0: (False, False), 1: (True, False), 2: (False, True), 3: (True, True)}
    g = (True,) * n + code[2] + code[3] + code[0] * (n - 2)
    first, second = ev.sw.sites[:2]
    assert ev.models(g)[first] == "gradient" and ev.models(g)[second] == "dataflow"
    assert ev.canonical(g) == (True,) * n + code[2] + code[0] * (n - 1)
    free = ev.free(g)
    base, size = ev.sw.slots[first], ev.sw.sizes[first]
    assert {(i - base) % 5 for i in free if base <= i < base + size} == {4}
    x = ev.start(g)
    assert np.all(x[base + 4: base + size: 5] == 1) and np.all(x[base + 3: base + size: 5] == 0)


def test_every_searchable_model_has_a_start_and_one_term_order():
    from clbl.bandlimit.transform import scaled_models
    from clbl.bandlimit.widths import CHOICES, LOCAL, SCALED, SEARCHABLE
    from clbl.ga.population import WIDTH_STARTS, fitted_terms

    # every searchable choice is a named width model, or the local sampling rule
    assert tuple(WIDTH_STARTS) == SEARCHABLE and set(SEARCHABLE) <= set(CHOICES) | {LOCAL}
    # term order: SCALED's, however the search names them
    assert scaled_models(["curvature", "gradient", "local", "dataflow", "moments"]) == SCALED
    assert SCALED == ("moments", "gradient", "curvature")  # (saved coefficients keep this order)
    # the local rule has no width to fit
    assert [fitted_terms(m, SCALED) for m in SEARCHABLE] == [(1, 2), (3,), (4,), (5,), ()]


def test_one_model_for_the_whole_shader_takes_one_gene():
    """search.width_choice "shader": the replace bits and one model code; every replaced node
    takes that model, the space is the shader alone plus each non-empty subset under each model
    (1 + k(2^n − 1) genomes, all canonical), and a genome scores as the shader it specializes
    to, as a per-node genome of the same models does."""
    from clbl.ga.population import PopulationEvaluator
    from clbl.scene import view_set
    from clbl.shader import load

    shader = load("shaders/circles1.glsl")
    views = list(view_set("paper", 16, 16))
    ev = PopulationEvaluator(shader, views, "tent", stride=2, widths=("dataflow", "moments",
                                                                      "gradient"),
                             choice="shader")
    per_node = PopulationEvaluator(shader, views, "tent", stride=2,
                                   widths=("dataflow", "moments", "gradient"), choice="node")
    n = ev.size
    assert ev.genome_length == n + 2
    count, every = ev.space()
    genomes = every()
    assert count == 1 + 3 * (2 ** n - 1) == len(set(genomes))
    assert all(ev.canonical(g) == g for g in genomes)
    assert {frozenset(ev.models(g).values()) for g in genomes} == {
        frozenset(), frozenset({"dataflow"}), frozenset({"moments"}), frozenset({"gradient"})}
    g = (True,) * n + (False, True)  # code 2: gradient, every node
    assert set(ev.models(g).values()) == {"gradient"} and len(ev.models(g)) == n
    assert ev.canonical((False,) * n + (True, True)) == (False,) * (n + 2)
    assert ev.canonical((True,) * n + (True, True)) == (True,) * n + (False, False)  # code 3
    same = (True,) * n + (False, True) * n  # every node gradient, per node
    assert per_node.models(same) == ev.models(g)
    assert ev.genome_errors([g])[0] == pytest.approx(per_node.genome_errors([same])[0],
                                                     rel=1e-6)
    with pytest.raises(ValueError, match="per node"):
        PopulationEvaluator(shader, views, "tent", widths=("dataflow", "local"), choice="shader")


def test_a_search_with_one_model_per_shader_records_it_and_reloads(tmp_path):
    import json

    from click.testing import CliRunner

    from clbl.cli import main
    from clbl.codegen.opencl import program_source
    from clbl.experiments.results import load_result

    out = tmp_path / "s"
    result = CliRunner().invoke(main, ["search", "shaders/circles1.glsl", "--size", "32",
                                       "--widths", "dataflow,gradient", "--width-choice",
                                       "shader", "-o", str(out)])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "metrics.json").read_text())
    assert data["search_width_choice"] == "shader" and data["search"]["width_choice"] == "shader"
    assert len(set(data["search"]["width_models"].values())) <= 1
    assert program_source(load_result(out).root) == (out / "bandlimited.cl").read_text()
    bad = CliRunner().invoke(main, ["search", "shaders/circles1.glsl", "--widths",
                                    "dataflow,local", "--width-choice", "shader", "-o",
                                    str(tmp_path / "x")])
    assert bad.exit_code == 2 and "--width-choice" in bad.output and "Traceback" not in bad.output
