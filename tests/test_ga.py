"""The search: pure seeded operators, the GA loop (exhaustive and genetic),
batched population evaluation against one-at-a-time renders, Nelder–Mead with a
tracked best and a NaN penalty, determinism, and the end-to-end result."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from clbl.bandlimit.transform import candidates, bandlimit, specialize
from clbl.ga import operators as op
from clbl.ga.algorithm import genetic_search
from clbl.ga.fit import PENALTY, fit_widths
from clbl.ga.population import _row_errors, PopulationEvaluator
from clbl.ga.presets import PRESETS, preset
from clbl.ga.search import run_search
from clbl.render import ShaderProgram
from clbl.scene import view_set
from clbl.shader import from_source, load


def test_operators_are_pure_and_seeded():
    a, b = (True,) * 8, (False,) * 8
    c1 = op.uniform_crossover(a, b, np.random.default_rng(1))
    assert c1 == op.uniform_crossover(a, b, np.random.default_rng(1))
    x, y = c1
    assert all(p != q for p, q in zip(x, y))  # complementary children
    assert a == (True,) * 8  # inputs untouched (tuples)
    m = op.mutate(a, 1.0, np.random.default_rng(0))
    assert m == b and op.mutate(a, 0.0, np.random.default_rng(0)) == a


def test_tournament_and_elite_prefer_low_error():
    pop = [(False, False), (True, False), (False, True), (True, True)]
    fitness = {g: float(i) for i, g in enumerate(pop)}
    assert op.tournament(pop, fitness, 50, np.random.default_rng(0)) == pop[0]
    assert op.elite(pop + pop, fitness, 2) == pop[:2]


def test_exhaustive_when_the_space_fits_the_budget():
    calls = []

    def evaluate(genomes):
        calls.append(list(genomes))
        return np.array([sum(g) for g in genomes], float)

    state = genetic_search(4, evaluate, PRESETS["quick"], seed=0)
    assert len(state.fitness) == 16 and len(calls) == 1
    assert state.best == ((False,) * 4, 0.0)
    assert state.log[0]["mode"] == "exhaustive"


def _target_error(genomes, target=(True, False) * 7):
    # a separable landscape with one optimum; Hamming distance to the target
    return np.array([sum(a != b for a, b in zip(g, target)) for g in genomes], float)


def test_genetic_search_finds_the_optimum_and_caches():
    seen = []

    def evaluate(genomes):
        seen.extend(genomes)
        return _target_error(genomes)

    state = genetic_search(14, evaluate, PRESETS["quick"], seed=3)
    assert state.log[0]["mode"] == "genetic"
    assert len(seen) == len(set(seen))  # each genome evaluated once
    assert state.best[1] <= 1.0
    assert len(state.log) == PRESETS["quick"].restarts * PRESETS["quick"].generations


def test_same_seed_same_log_different_seed_differs():
    logs = [genetic_search(14, _target_error, PRESETS["quick"], seed=s).log for s in (5, 5, 6)]
    assert logs[0] == logs[1]
    assert logs[0] != logs[2]


def test_interrupt_keeps_the_best_so_far():
    count = {"n": 0}

    def evaluate(genomes):
        count["n"] += 1
        if count["n"] == 3:
            raise KeyboardInterrupt
        return _target_error(genomes)

    state = genetic_search(14, evaluate, PRESETS["quick"], seed=0)
    assert state.interrupted and state.fitness
    assert state.best[1] == min(state.fitness.values())


def test_nelder_mead_tracks_the_best_and_penalizes_nan():
    def objective(x):
        if x[1] > 3.0:
            return math.nan  # nlopt must never see a NaN
        return (x[0] - 1.5) ** 2 + (x[1] - 0.5) ** 2 + 0.1

    fit = fit_widths(objective, np.array([0.2, 0.2, 9.0]), np.array([0, 1]), restarts=3,
                     max_evals=300, seed=0)
    assert fit.error == pytest.approx(0.1, abs=1e-6)
    np.testing.assert_allclose(fit.coefficients[:2], [1.5, 0.5], atol=1e-2)
    assert fit.coefficients[2] == 9.0  # fixed coordinates untouched
    assert fit.start_error > fit.error and PENALTY > 1


def test_restarts_stop_after_patience_and_coarse_fits_are_polished():
    calls = {"fine": 0, "coarse": 0}

    def fine(x):
        calls["fine"] += 1
        return (x[0] - 1.5) ** 2 + (x[1] - 0.5) ** 2 + 0.1

    def coarse(x):  # a cheaper, slightly wrong objective: its optimum is off by 0.05
        calls["coarse"] += 1
        return (x[0] - 1.55) ** 2 + (x[1] - 0.45) ** 2

    x0, free = np.array([0.2, 0.2]), np.array([0, 1])
    full = fit_widths(fine, x0, free, restarts=40, max_evals=200, seed=0)
    early = fit_widths(fine, x0, free, restarts=40, max_evals=200, seed=0, patience=3)
    assert early.evaluations < full.evaluations / 4  # a converged fit stops restarting
    assert early.error == pytest.approx(full.error, abs=1e-6)
    calls.update(fine=0, coarse=0)
    fit = fit_widths(fine, x0, free, restarts=5, max_evals=200, seed=0, coarse=coarse)
    # the restarts ran on the coarse objective, the polish on the fine one, which is reported
    assert calls["coarse"] > 3 * calls["fine"] > 0
    assert fit.error == pytest.approx(fine(fit.coefficients), abs=1e-12)
    assert fit.error == pytest.approx(0.1, abs=1e-6)
    assert fit.evaluations == calls["fine"] + calls["coarse"] - 1  # the check above


@pytest.fixture(scope="module")
def circles():
    shader = load("shaders/circles1.glsl")
    views = list(view_set("paper", 48, 48))
    return shader, views, PopulationEvaluator(shader, views, "box", stride=2)


def test_population_launch_matches_single_renders(circles):
    shader, views, ev = circles
    assert ev.size == 2  # the step and ss² + tt² (one piecewise of its fracts and squares)
    genomes = [(True, False), (False, False), (True, True), (False, True)]
    coefficients = ev.start(genomes[0])
    coefficients[ev.size:] *= 1.3
    batched = ev.errors([ev.row(g, coefficients) for g in genomes])
    for genome, error in zip(genomes, batched):
        final = specialize(shader.root, genome, ev.sw, coefficients, "box")
        image = ShaderProgram(final.root).render_1spp(views)
        sub = image.reshape(len(views), -1, image.shape[-1])[:, ev.pixels]
        # the search's own score of the single render (error by footprint octave)
        want = _row_errors(sub[None], ev.reference, ev.bands)[0]
        assert want == pytest.approx(error, rel=1e-4, abs=1e-6)


@pytest.mark.parametrize("rule, k", [("local", 6), ("faded", 4)])
def test_another_program_is_scored_on_the_training_pixels_as_a_whole_render_is(circles, rule,
                                                                               k):
    """program_error (a fallback's fitting error) renders the training pixels alone: the
    same score as the whole views rendered and those pixels taken."""
    from clbl.bandlimit.transform import fallback_shader

    shader, views, ev = circles
    root = fallback_shader(shader.root, rule, k, "box").root
    image = ShaderProgram(root).render_1spp(views, ev.settings)
    sub = image.reshape(len(views), -1, image.shape[-1])[:, ev.pixels]
    want = _row_errors(sub[None], ev.reference, ev.bands)[0]
    assert ev.program_error(root) == pytest.approx(want, rel=1e-5, abs=1e-7)


def test_unrolled_copies_of_a_site_get_their_own_widths():
    # perlin's pnoise is one source site repeated by a 4-octave loop; each octave's width
    # doubles, so one shared width would misfit three of them: the population kernel at the
    # dataflow coefficients must render exactly the dataflow band-limited shader.
    shader = load("shaders/perlin.glsl")
    views = list(view_set("paper", 48, 48))
    ev = PopulationEvaluator(shader, views, "tent", stride=2, widths=("dataflow",))
    kinds = candidates(shader.root)
    noise = next(s for s in ev.sw.sites if kinds[s] == "pnoise")
    assert ev.sw.sizes[noise] == 4 * 2 * 3  # 4 copies x vec2 x (c0, c1, c2)
    for genome in [tuple(s == noise for s in ev.sw.sites), (True, True)]:
        chosen = [s for s, b in zip(ev.sw.sites, genome) if b]
        image = ShaderProgram(bandlimit(shader.root, chosen, "tent").root).render_1spp(views)
        sub = np.clip(image.reshape(len(views), -1, image.shape[-1])[:, ev.pixels], 0, 1)
        want = _row_errors(sub[None], ev.reference, ev.bands)[0]
        assert ev.genome_errors([genome])[0] == pytest.approx(want, rel=1e-5)
        final = specialize(shader.root, genome, ev.sw, ev.start(genome), "tent")
        np.testing.assert_allclose(ShaderProgram(final.root).render_1spp(views), image,
                                   atol=1e-5)


def test_thinned_evaluator_scores_its_pixel_subset(circles):
    shader, views, ev = circles
    thin = ev.thinned(2)
    assert thin.pixels.size < ev.pixels.size / 3 and np.isin(thin.pixels, ev.pixels).all()
    assert thin.program is ev.program and ev.thinned(1) is ev
    genome = (True, True)
    coefficients = ev.start(genome)
    final = specialize(shader.root, genome, ev.sw, coefficients, "box")
    image = ShaderProgram(final.root).render_1spp(views, ev.settings)
    flat = image.reshape(len(views), -1, image.shape[-1])
    reference = ev.reference[:, np.isin(ev.pixels, thin.pixels)]
    before = ev.evaluations
    error = thin.errors([thin.row(genome, coefficients)])[0]
    assert thin.bands.shape == reference.shape[:2]
    want = _row_errors(flat[:, thin.pixels][None], reference, thin.bands)[0]
    assert want == pytest.approx(error, rel=1e-4, abs=1e-6)
    assert ev.evaluations == before + 1  # counted in the parent


def test_search_is_deterministic_and_beats_replace_all(tmp_path):
    quick = dataclasses.replace(preset("quick"), fit_restarts=2, fit_evals=40)
    shader = load("shaders/circles1.glsl")
    runs = [run_search(shader, quick, seed=1, kernel="box", log_path=tmp_path / f"{i}.jsonl",
                       show_progress=False, size=64) for i in range(2)]
    a, b = runs
    assert (tmp_path / "0.jsonl").read_text() == (tmp_path / "1.jsonl").read_text()
    assert a.chosen == b.chosen and a.coefficients == b.coefficients
    for ev in (a.training, a.heldout):
        assert ev.rmse["bl"] < ev.rmse["replace_all"]
        assert ev.rmse["bl"] <= ev.rmse["searched"] + 1e-3
    assert a.train_error["fitted"] <= a.train_error["start_of_fit"]
    assert set(a.training.metrics()["time_ratio"]) >= {"ss16_over_bl", "bl_over_1spp"}


def test_error_cost_objective_gives_a_pareto_front():
    shader = from_source("float shade(vec2 uv) { return fract(uv.s) * step(0.5, fract(uv.t)); }")
    quick = dataclasses.replace(preset("quick"), fit_restarts=1, fit_evals=10)
    r = run_search(shader, quick, seed=0, kernel="box", objectives=("error", "cost"),
                   show_progress=False, size=32)
    costs = [p["cost"] for p in r.pareto]
    errors = [p["error"] for p in r.pareto]
    assert costs == sorted(costs) and errors == sorted(errors, reverse=True)
    # each point also measured on the axes of the supersampler's cost curve: its kernel time in
    # one-sample shades and its RMSE against the ground truth
    assert all(p["measured"]["cost"] > 0 and 0 <= p["measured"]["rmse"] <= 1 for p in r.pareto)
    assert min(p["measured"]["rmse"] for p in r.pareto) < r.training.rmse["1spp"]


def test_interrupt_during_the_ga_still_gives_a_result(monkeypatch):
    from clbl.ga import search as search_module

    real = search_module.genetic_search

    def interrupted(*args, **kwargs):
        state = real(*args, **kwargs)
        state.interrupted = True  # as if Ctrl-C arrived after the first batch
        return state

    monkeypatch.setattr(search_module, "genetic_search", interrupted)
    quick = dataclasses.replace(preset("quick"), fit_restarts=1, fit_evals=5)
    r = run_search(load("shaders/pulse.glsl"), quick, seed=0, kernel="box",
                   show_progress=False, size=32)
    assert r.interrupted and r.chosen is not None and r.final_root is not None
    assert r.training is None and r.heldout is None  # (returned at once: not evaluated)


def _bowl(x):
    return (x[0] - 1.5) ** 2 + (x[1] - 0.5) ** 2 + 0.1


def test_batched_restarts_run_in_lockstep_and_are_deterministic():
    """parallel > 1: each round of the wave is one call of ``rows`` with every live simplex's
    point, the fit converges like the sequential one, and thread timing changes nothing."""
    sizes = []

    def rows(X):
        sizes.append(len(X))
        return np.array([_bowl(x) for x in X])

    x0, free = np.array([0.2, 0.2, 9.0]), np.array([0, 1])
    runs = [fit_widths(_bowl, x0, free, restarts=8, max_evals=150, seed=3, rows=rows,
                       parallel=4, patience=None) for _ in range(2)]
    assert runs[0].error == pytest.approx(0.1, abs=1e-6) and runs[0].coefficients[2] == 9.0
    np.testing.assert_array_equal(runs[0].coefficients, runs[1].coefficients)
    assert max(sizes) == 4 and np.mean(sizes) > 2  # most launches carry several simplices
    # the waves' points went through rows; the first restart (alone, from x0) did not
    assert 0 < sum(sizes) < 2 * (runs[0].evaluations - 1)
    sequential = fit_widths(_bowl, x0, free, restarts=8, max_evals=150, seed=3)
    assert runs[0].error == pytest.approx(sequential.error, abs=1e-6)


def test_batched_restarts_keep_the_best_on_ctrl_c():
    import threading

    before = threading.active_count()
    seen = []

    def rows(X):
        if len(seen) == 12:
            raise KeyboardInterrupt
        seen.append(min(_bowl(x) for x in X))
        return np.array([_bowl(x) for x in X])

    x0, free = np.array([0.2, 0.2]), np.array([0, 1])
    fit = fit_widths(_bowl, x0, free, restarts=8, max_evals=150, seed=0, rows=rows, parallel=4)
    assert fit.interrupted and threading.active_count() == before  # no thread left behind
    assert fit.error <= min(seen) + 1e-12 and fit.error < _bowl(x0)
    assert fit.error == pytest.approx(_bowl(fit.coefficients), abs=1e-12)


@pytest.mark.parametrize("factor", [1, 2])
def test_a_coarse_genetic_search_ranks_its_best_by_every_training_pixel(monkeypatch, factor):
    """Preset.ga_coarse: the genetic search scores genomes on every factor-th training pixel in
    x and y, and the ga_rescore best are ranked by their errors on all of them."""
    from clbl.ga.search import _Search
    from clbl.protocol import Protocol

    scored = []  # the pixel count of each genome_errors call
    real = PopulationEvaluator.genome_errors

    def spy(self, genomes):
        scored.append(self.pixels.size)
        return real(self, genomes)

    monkeypatch.setattr(PopulationEvaluator, "genome_errors", spy)
    budget = dataclasses.replace(preset("quick"), ga_coarse=factor, ga_rescore=6)
    run = _Search(load("shaders/circles1.glsl"), budget, 0, "box", ("error",), Protocol(),
                  view_set("paper", 48, 48), view_set("heldout", 48, 48))
    assert run._reference() and run._ga(None, False)
    ev, full = run.ev, run.ev.pixels.size
    if factor == 1:
        assert set(scored) == {full}
        return
    assert scored[0] < full / 3 and scored[-1] == full and len(scored) >= 2
    head = run.ranked[:6]
    errors = [ev.scores[ev.canonical(g)] for g in head]
    assert errors == sorted(errors)
    assert len(run.ranked) == max(budget.fit_screen, 3)


def test_fits_tied_within_the_noise_are_offered_cheapest_first(monkeypatch):
    """Fits of the best fit's nodes under other width models whose estimated truth error is
    within NOISE_MARGIN of its are a tie: the cheapest is offered first (a gradient width 0.5%
    better and 60% costlier than the dataflow width of the same node is not taken); a fit
    clearly better wins whatever it costs, and fits of other nodes keep their order by error."""
    from types import SimpleNamespace

    from clbl.ga import search as search_module
    from clbl.ga.search import NOISE_MARGIN

    # genomes (node 1, node 2, model bit): the model bit 1 is the gradient width, costlier
    costs = {(True, False, False): 11.0, (True, False, True): 18.0, (False, True, False): 5.0,
             (False, False, False): 1.0}
    monkeypatch.setattr(search_module, "_cost", lambda ev, genome, kernel: costs[genome])
    s = object.__new__(search_module._Search)
    noise = {"target": 0.0}  # the baseline's own fitting error: the reference's noise
    s.ev = SimpleNamespace(sixteen_error=lambda: noise["target"], replaced=lambda g: g[:2])
    s.kernel = "tent"
    fit = lambda e, g: (e, g, None)  # noqa: E731
    dataflow, gradient = (True, False, False), (True, False, True)
    other, none = (False, True, False), (False, False, False)
    tied = [fit(0.01976, gradient), fit(0.01987, dataflow), fit(0.05, none)]
    assert [f[1] for f in s._cheapest_ties(tied)] == [dataflow, gradient, none]
    better = [fit(0.019 * (1 - 2 * NOISE_MARGIN), gradient), fit(0.019, dataflow)]
    assert [f[1] for f in s._cheapest_ties(better)] == [gradient, dataflow]
    # a cheaper fit of other nodes, as close: the fitting reference's order stands
    assert [f[1] for f in s._cheapest_ties([fit(0.01976, gradient), fit(0.01977, other)])] == [
        gradient, other]
    # where the reference's noise dwarfs the truth error, fitting errors 0.1% apart estimate
    # truth errors 4% apart (a zig-zag at 32²): no tie
    noise["target"] = 0.1464
    close = [fit(0.10444, gradient), fit(0.10453, dataflow)]
    assert [f[1] for f in s._cheapest_ties(close)] == [gradient, dataflow]
