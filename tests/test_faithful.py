"""Faithful, not only low RMSE: the band-limited shader is the shader itself as the footprint
goes to 0, its fitted widths vanish with the footprint and stay within WIDTH_RANGE of their
model's, no rule makes NaN or infinity where the shader computes a number, the search's
objective weighs every footprint octave, and a result that loses the contrast the reference
keeps is never returned."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from clbl.bandlimit.transform import bandlimit, can_split, split_shader
from clbl.bandlimit.widths import CHOICES, DEFAULT_WIDTHS
from clbl.ga.population import WIDTH_RANGE, PopulationEvaluator, fitted_terms
from clbl.metrics.bands import MAX_OCTAVES, banded_rmse, contrast_losses, octaves
from clbl.render import ShaderProgram
from clbl.scene import view_set
from clbl.shader import load

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from test_conventions import FILES as CORPUS_FILES  # noqa: E402
from test_conventions import options as corpus_options  # noqa: E402

SHADERS = sorted((ROOT / "shaders").glob("*.glsl")) + CORPUS_FILES
MODELS = CHOICES


def _load(path: Path):
    return load(path, corpus_options(path) if "conventions" in path.parts else None)


def _points(n: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    out = {"uv": rng.uniform(-6, 6, (n, 2)).astype(np.float32),
           "time": np.full(n, 2.0, np.float32)}
    for name in ("position", "normal", "light_dir", "view_dir"):
        out[name] = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
    return out


@pytest.fixture(scope="module", params=SHADERS, ids=[f"{p.parent.name}/{p.name}" for p in SHADERS])
def shader(request):
    return _load(request.param)


_LAST: dict = {}  # the last shader's programs: its own, and replace-all by width model


def _kept(shader) -> dict:
    """The programs of ``shader`` built so far, for its other tests (pytest runs a module
    fixture's tests together, so one shader's are kept at a time): each test band-limited
    and compiled them again."""
    if _LAST.get("shader") is not shader:
        _LAST.clear()
        _LAST["shader"] = shader
    return _LAST


def _replace_all(shader, model: str = DEFAULT_WIDTHS) -> tuple:
    """(root, program) of ``shader`` with every node replaced under ``model``."""
    kept = _kept(shader)
    if model not in kept:
        root = bandlimit(shader.root, "all", "tent", model).root
        kept[model] = root, ShaderProgram(root)
    return kept[model]


def _itself(shader) -> ShaderProgram:
    kept = _kept(shader)
    if "itself" not in kept:
        kept["itself"] = ShaderProgram(shader.root)
    return kept["itself"]


def test_band_limited_is_the_shader_where_the_footprint_is_zero(shader):
    """Every rule of every width model, every node replaced: at σ = 0 the same values, to
    the bit where the shader's own arithmetic is (a hash's polynomial rearranged would round
    otherwise; the nodes keep the original there)."""
    points = _points(1500)
    want = np.asarray(_itself(shader).evaluate(points))
    for model in MODELS:
        got = np.asarray(_replace_all(shader, model)[1].evaluate(
            points | {"sigma": np.zeros((1500, 2), np.float32)}))
        np.testing.assert_allclose(got, want, atol=1e-5, err_msg=model)


def test_no_rule_makes_nan_where_the_shader_computes_a_number(shader):
    points = _points(1500, seed=1)
    rng = np.random.default_rng(2)
    sigma = (10.0 ** rng.uniform(-6, 1, (1500, 2))).astype(np.float32)
    want = np.asarray(_itself(shader).evaluate(points))
    for model in MODELS:
        got = np.asarray(_replace_all(shader, model)[1].evaluate(points | {"sigma": sigma}))
        assert not (~np.isfinite(got) & np.isfinite(want)).any(), model


def test_the_split_is_the_shader_at_zero_and_makes_no_nan(shader):
    """The search's split fallback (3 points, the default model's closed forms under the rest
    of the footprint) on every shader it takes: the shader itself at σ = 0, and no NaN or
    infinity where the shader computes a number."""
    bl = _replace_all(shader)[0]
    if not can_split(bl):
        with pytest.raises(ValueError):
            split_shader(bl, 3, "tent")
        return
    rule = ShaderProgram(split_shader(bl, 3, "tent").root)
    points = _points(800, seed=3)
    want = np.asarray(_itself(shader).evaluate(points))
    zero = np.asarray(rule.evaluate(points | {"sigma": np.zeros((800, 2), np.float32)}))
    np.testing.assert_allclose(zero, want, atol=1e-5)
    sigma = (10.0 ** np.random.default_rng(4).uniform(-6, 1, (800, 2))).astype(np.float32)
    got = np.asarray(rule.evaluate(points | {"sigma": sigma}))
    assert not (~np.isfinite(got) & np.isfinite(want)).any()


def test_fitted_widths_vanish_with_the_footprint_and_stay_in_range():
    shader = load(ROOT / "shaders" / "circles1.glsl")
    views = list(view_set("paper", 32, 32))
    ev = PopulationEvaluator(shader, views, "tent", stride=2,
                             widths=("dataflow", "moments", "gradient"))
    k = ev.sw.stride
    for model in ("dataflow", "moments", "gradient"):
        assert 0 not in fitted_terms(model, ev.sw.scaled)  # no floor: w(σ = 0) = 0
    for genome in [(True,) * ev.genome_length, (True, True) + (False,) * (ev.genome_length - 2)]:
        x0 = ev.start(genome)
        free = ev.free(genome)
        lower, upper = ev.bounds(genome, x0)
        assert free.size and not np.any((free - ev.size) % k == 0)  # never c0
        assert (lower == 0).all() and (upper <= WIDTH_RANGE * max(np.abs(x0).max(), 1.0)).all()
        assert (upper >= np.abs(x0[free]) - 1e-12).all()  # the start lies inside


def test_octaves_grow_away_from_the_camera():
    views = list(view_set("paper", 64, 64))[:1]
    pixels = np.arange(64 * 64)
    bands = octaves(views, pixels).reshape(64, 64)
    assert bands[-1].max() <= 1 < bands[20].min() <= MAX_OCTAVES  # near rows, far rows
    assert (bands[0] == MAX_OCTAVES).all()  # above the horizon: the sky


def test_a_flat_image_cannot_win_by_the_far_field():
    """A pattern near (few pixels, octave 0) and grey far (many, octave 3): a flat grey image
    has the lower RMSE, but not the lower error by octave."""
    rng = np.random.default_rng(0)
    near, far = 40, 4000
    bands = np.concatenate([np.zeros(near, np.int32), np.full(far, 3, np.int32)])[None]
    pattern = np.where(np.arange(near) % 2, 0.9, 0.1)
    reference = np.concatenate([pattern, np.full(far, 0.5)])[None, :, None]
    flat = np.full_like(reference, 0.5)
    kept = reference + np.concatenate([np.zeros(near), rng.normal(0, 0.06, far)])[None, :, None]
    sq = np.stack([(flat - reference) ** 2, (kept - reference) ** 2]).mean(-1)
    plain = np.sqrt(sq.reshape(2, -1).mean(1))
    assert plain[0] < plain[1]  # RMSE prefers the flat image
    banded = banded_rmse(sq, bands)
    assert banded[1] < banded[0]  # the octaves do not


def test_contrast_loss_tells_a_flat_image_from_a_smooth_one():
    rng = np.random.default_rng(1)
    n = 2000
    bands = np.zeros((1, n), np.int32)
    signal = 0.5 + 0.3 * np.sin(np.linspace(0, 40, n))
    noise = lambda: rng.normal(0, 0.2, n)  # noqa: E731  a few samples' aliasing
    reference, twin = ((signal + noise())[None, :, None] for _ in range(2))
    assert contrast_losses(np.full((1, n, 1), 0.5), reference, bands, twin)
    assert not contrast_losses(signal[None, :, None], reference, bands, twin)
    # where the reference varies by its noise alone, a smooth image loses nothing
    grey = (0.5 + noise())[None, :, None], (0.5 + noise())[None, :, None]
    assert not contrast_losses(np.full((1, n, 1), 0.5), grey[0], bands, grey[1])


def test_the_search_falls_back_to_local_sampling_when_every_fit_flattens(monkeypatch):
    from clbl.bandlimit.transform import fallback_shader
    from clbl.ga import population
    from clbl.ga.presets import preset
    from clbl.ga.search import run_search

    monkeypatch.setattr(population.PopulationEvaluator, "contrast_losses",
                        lambda self, row, against=None: [
                            {"band": 0, "reference": 0.3, "image": 0.01}])
    shader = load(ROOT / "shaders" / "checker.glsl")
    result = run_search(shader, preset("quick"), 0, "tent", show_progress=False, size=32)
    assert result.chosen == [] and result.stats["rejected_for_contrast"]
    assert result.stats["fallback"]["reason"] == "lost the pattern where the shader shows it"
    # not the shader at one sample: the shader averaged over its footprint (docs/method.md
    # §4.5, §4.6)
    assert result.final_root == fallback_shader(shader.root, result.fallback_rule,
                                                result.local_samples, "tent").root
    for ev in (result.training, result.heldout):
        assert ev.rmse["bl"] < ev.rmse["1spp"]
    points = _points(256) | {"sigma": np.zeros((256, 2), np.float32)}
    np.testing.assert_array_equal(ShaderProgram(result.final_root).evaluate(points),
                                  ShaderProgram(shader.root).evaluate(points))


def test_a_band_of_a_few_noisy_pixels_shows_no_contrast():
    """A far band of a few dozen pixels, its reference 16 samples of a 0/1 pattern: the
    noise-corrected variance is the estimate's own error, no contrast (at 32x32 the pulse's
    exact blur was refused for it); a pattern of the same few pixels still shows."""
    rng = np.random.default_rng(3)
    lost = 0
    for _ in range(50):
        n = 24
        bands = np.zeros((1, n), np.int32)
        reference, twin = (rng.binomial(16, 0.5, (1, n, 1)) / 16 for _ in range(2))
        lost += bool(contrast_losses(np.full((1, n, 1), 0.5), reference, bands, twin))
    assert lost <= 2
    pattern = (np.arange(24) % 2).astype(float)[None, :, None]
    assert contrast_losses(np.full((1, 24, 1), 0.5), pattern, np.zeros((1, 24), np.int32),
                           pattern)


def test_a_grey_band_where_the_shader_itself_aliases_is_no_loss_of_the_pattern():
    """A far band the band-limited image greys while the truth keeps some pattern (the
    footprint's correlation, which separable widths lack): against the shader itself at one
    sample, whose aliasing is no nearer the pattern there, it is no loss; against an image
    that shows the pattern, it is."""
    rng = np.random.default_rng(5)
    n = 4000
    bands = np.zeros((1, n), np.int32)
    pattern = 0.5 + 0.2 * np.sign(np.sin(np.linspace(0, 300, n)))
    reference = pattern[None, :, None]
    grey = np.full((1, n, 1), 0.5)
    aliasing = rng.integers(0, 2, (1, n, 1)).astype(float)  # one sample of a 0/1 pattern
    assert contrast_losses(grey, reference, bands)
    assert not contrast_losses(grey, reference, bands, against=aliasing)
    assert contrast_losses(grey, reference, bands, against=reference + 0.01)


OVERFLOWING = ("float shade(vec2 uv) { float x = fract(uv.x * 1e4) * 1e18; float y = x * x; "
               "return fract(y * 1e-30); }")


def test_no_rule_makes_an_infinity_or_a_nan_the_shader_does_not():
    """The square rule E[x²] = μ² + w² of a wide x overflows float32 where x² itself is finite
    (webgl-noise's simplex made inf and NaN so on a thousand pixels): the band-limited shader
    falls back to the shader as written there (an N.Guard), in numpy and on the device."""
    from clbl.ir import nodes as N
    from clbl.ir.evaluate import evaluate_ir
    from clbl.render import ShaderProgram
    from clbl.shader import from_source

    shader = from_source(OVERFLOWING)
    bl = bandlimit(shader.root, "all", "tent").root
    assert isinstance(bl, N.Guard)
    rng = np.random.default_rng(0)
    n = 1024
    inputs = {"uv": rng.uniform(0, 4, (n, 2)).astype(np.float32),
              "sigma": rng.uniform(0, 0.2, (n, 2)).astype(np.float32),
              "sigma_st": np.zeros(n, np.float32)}
    original = evaluate_ir(shader.root, inputs)
    raw = evaluate_ir(bl.value, inputs)  # the rules' value, unguarded
    assert np.isfinite(original).all() and not np.isfinite(raw).all()
    got = evaluate_ir(bl, inputs)
    bad = ~np.isfinite(raw)
    np.testing.assert_array_equal(got[bad], original[bad])
    np.testing.assert_array_equal(got[~bad], raw[~bad])
    assert np.isfinite(ShaderProgram(bl).evaluate(inputs)).all()
