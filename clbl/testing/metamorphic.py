"""The metamorphic corpus: one pattern spelled many ways must band-limit alike.

``tests/metamorphic/<idiom>/<spelling>.glsl`` holds, per idiom (a checkerboard, a
pulse train, each of the suite shaders...), several spellings that compute the same
function of ``uv`` as different shader authors would write it: ternaries, early
returns, ``step`` or comparisons either way round, ``mod``/``fract``/``floor``
arithmetic, helpers, loops, vec2 code, HLSL names.  The suite idioms' first spelling,
named ``a_suite``, is the suite shader itself, read from ``shaders/<idiom>.glsl`` (not a
copy that could drift from it).

Two measurements keep the corpus and clbl honest:

* :meth:`IdiomResult.unfiltered` -- the spellings agree *before* band-limiting: their
  ground truths and 1-spp renders match the first spelling's (the corpus is right);
* :meth:`IdiomResult.outliers` -- they agree *after* it: every spelling's band-limited
  error (replace-all, or the quick search) is within ``TOLERANCE`` of the best
  spelling's (clbl does not depend on how the pattern was written).

Every error is measured against one ground truth per idiom, the first spelling's, so
that the spellings are compared on the same reference.  ``KNOWN_FAILING`` lists the
(idiom, method) pairs whose spellings do not agree yet; ``tests/test_metamorphic.py``
expects exactly those to fail and ``bench/metamorphic.py`` prints the table.
"""

from __future__ import annotations

import functools
import math
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from clbl.bandlimit.transform import bandlimit
from clbl.bandlimit.widths import DEFAULT_WIDTHS
from clbl.library.spec import DEFAULT_KERNEL
from clbl.metrics import rmse
from clbl.protocol import Protocol, evaluate
from clbl.render import ShaderProgram
from clbl.scene import SEEDS, view_set
from clbl.shader import Shader, load

CORPUS = Path(__file__).resolve().parents[2] / "tests" / "metamorphic"
SUITE_SHADERS = Path(__file__).resolve().parents[2] / "shaders"
SUITE = ("step", "ridges", "pulse", "noise1", "checker", "circles1", "wood", "brick",
         "noise2", "circles2", "perlin")
SUITE_SPELLING = "a_suite"
METHODS = ("replace_all", "search")
TOLERANCE = 0.05  # every spelling's band-limited RMSE <= (1 + TOLERANCE) x the best one's

# Unfiltered agreement (see tests/test_metamorphic.py for the reasoning): filtered renders
# (spp_check samples, the same sample positions for every spelling) within CHECK_RMSE of
# the first spelling's, and at most PIXEL_FRACTION of the 1-spp pixels differing by more
# than PIXEL_DELTA (a sample within float rounding of an edge).
CHECK_RMSE = 1e-3
PIXEL_DELTA = 1e-3
PIXEL_FRACTION = 2e-3

# (idiom, method) pairs whose spellings do not band-limit alike yet: the test of the
# issue is a strict xfail for exactly these, so an entry must go when its mechanism lands.
# Measured at the test's settings (48x48, paper views); the comments name the spellings
# furthest from the best one, as ratios of their RMSE to the best.
KNOWN_FAILING: frozenset[tuple[str, str]] = frozenset({
    # replace-all, tent kernel, dataflow widths: b_disc_helper (a sentinel height compared
    # with the running maximum) now reaches the nested ifs' conditions (docs/canonical.md, "a
    # sentinel compared"), 0.1743 against a_suite's 0.1741 at 128x128; f_scalar's squares
    # written as dx * dx are candidates that dot(d, d)'s are not (1.46x the best at 128x128),
    # and g_continue_style is 5.8% below the rest
    ("circles2", "replace_all"),
    # the quick search at 32x32: every idiom whose spellings reach one candidate set searches
    # alike (brick since the search scores by footprint octave and its fitted widths have no
    # floor), circles2 since every spelling falls back to the same whole-shader rule (the
    # cell rule beside the local one), noise2 since clbl's own pnoise is a lattice
    # (Builtin.lattice) and every spelling falls back to the same faded rule.
    # brick: every spelling chooses the same nodes (the floor, an octave and both piecewise
    # forms, dataflow widths) and replace-all agrees within 0.1%, but the fitted results land
    # apart since the footprint's cross term (clbl.bandlimit.cross) took the forms' error
    # down: 1.07-1.12 (the suite's spelling, c_fract_offset, d_abs_window, e_vec2), the others
    # within 1.01 (the fit's parameters follow each spelling's site order)
    ("brick", "search"),
})


def idioms(root: Path = CORPUS) -> dict[str, tuple[Path, ...]]:
    """Idiom name -> its spelling files, both sorted (the first spelling is the reference:
    for a suite idiom, the suite shader)."""
    found = {}
    for folder in sorted(p for p in Path(root).iterdir() if p.is_dir()):
        files = tuple(sorted(folder.glob("*.glsl")))
        if folder.name in SUITE:
            files = (SUITE_SHADERS / f"{folder.name}.glsl", *files)
        if files:
            found[folder.name] = files
    return found


def spelling(path: Path) -> str:
    path = Path(path)
    return SUITE_SPELLING if path.parent == SUITE_SHADERS else path.stem


def load_spelling(path: Path) -> Shader:
    """:func:`clbl.shader.load`, once per file version (tests check then measure each)."""
    path = Path(path).resolve()
    return _load(path, path.stat().st_mtime_ns)


@functools.lru_cache(maxsize=None)
def _load(path: Path, mtime_ns: int) -> Shader:
    return load(path)


def known_failing(idiom: str, method: str) -> bool:
    return (idiom, method) in KNOWN_FAILING


@dataclass(frozen=True)
class Settings:
    """How an idiom is measured: image size, views and sample counts of the protocol."""

    size: int = 48
    views: str = "paper"
    view_count: int = 5  # the first views of the set
    spp_truth: int = 1024  # the idiom's ground truth (the reference spelling's)
    spp_check: int = 64  # every spelling's own filtered render, for the unfiltered check
    kernel: str = DEFAULT_KERNEL
    widths: str = DEFAULT_WIDTHS
    search_size: int = 32
    search_preset: str = "quick"
    seed: int = 0

    def view_list(self, size: int | None = None) -> list:
        s = size or self.size
        return list(view_set(self.views, s, s))[: self.view_count]

    @property
    def protocol(self) -> Protocol:
        return Protocol(spp_truth=self.spp_truth)

    @property
    def check_protocol(self) -> Protocol:
        """The protocol of each spelling's renders: its 'truth' is the cheap check render."""
        return Protocol(spp_truth=self.spp_check)


@dataclass
class Spelling:
    """One spelling's renders (V, H, W, C) and errors against the idiom's ground truth."""

    idiom: str
    name: str
    path: Path
    images: dict[str, np.ndarray] = field(default_factory=dict)
    rmse: dict[str, float] = field(default_factory=dict)
    crashes: dict[str, str] = field(default_factory=dict)  # method -> traceback summary
    nonfinite: dict[str, int] = field(default_factory=dict)  # method -> NaN/Inf pixels
    # the search's own final evaluation: view set -> (bl's RMSE, 1 spp's), for the honesty
    # check (a searched result is never further from the truth than one sample)
    searched: dict[str, tuple[float, float]] = field(default_factory=dict)

    def count_nonfinite(self) -> None:
        for method, image in self.images.items():
            bad = int(np.count_nonzero(~np.all(np.isfinite(image), axis=-1)))
            if bad:
                self.nonfinite[method] = bad


@dataclass(frozen=True)
class Agreement:
    """A spelling's unfiltered renders against the reference spelling's."""

    check_rmse: float  # of the spp_check-sample filtered renders
    differing_fraction: float  # of 1-spp pixels, by more than PIXEL_DELTA in any channel

    @property
    def ok(self) -> bool:
        return self.check_rmse <= CHECK_RMSE and self.differing_fraction <= PIXEL_FRACTION


@dataclass
class IdiomResult:
    idiom: str
    settings: Settings
    spellings: list[Spelling]

    @property
    def reference(self) -> Spelling:
        return self.spellings[0]

    def unfiltered(self) -> dict[str, Agreement]:
        """Each spelling (the reference too) against the reference, before band-limiting."""
        ref = self.reference.images
        out = {}
        for s in self.spellings:
            one = np.clip(s.images["1spp"], 0, 1) - np.clip(ref["1spp"], 0, 1)
            differing = np.any(np.abs(one) > PIXEL_DELTA, axis=-1)
            out[s.name] = Agreement(rmse(s.images["check"], ref["check"]),
                                    float(np.mean(differing)))
        return out

    def errors(self, method: str) -> dict[str, float]:
        """Spelling -> RMSE of ``method`` ('1spp', '16spp', 'replace_all', 'search');
        NaN where it crashed or was not measured."""
        return {s.name: s.rmse.get(method, math.nan) for s in self.spellings}

    def best(self, method: str) -> float:
        finite = [v for v in self.errors(method).values() if math.isfinite(v)]
        return min(finite) if finite else math.nan

    def spread(self, method: str) -> float:
        """(max - min) / min of the spellings' RMSE; inf if one crashed or rendered NaN."""
        values = list(self.errors(method).values())
        if not values or not all(math.isfinite(v) for v in values):
            return math.inf
        low = min(values)
        return (max(values) - low) / low if low > 0 else (0.0 if max(values) == 0 else math.inf)

    def outliers(self, method: str, tolerance: float = TOLERANCE) -> dict[str, float]:
        """Spellings whose RMSE exceeds (1 + tolerance) x the best one's -> their ratio to
        the best (inf where it crashed or rendered NaN)."""
        best = self.best(method)
        out = {}
        for name, value in self.errors(method).items():
            if not math.isfinite(value) or not math.isfinite(best):
                out[name] = math.inf
            elif value > (1 + tolerance) * best:
                out[name] = value / best
        return out


def _crash(exc: BaseException) -> str:
    """The exception and the innermost frames, for the crash list of a report."""
    frames = traceback.extract_tb(exc.__traceback__)[-3:]
    where = "; ".join(f"{Path(f.filename).name}:{f.lineno} {f.name}" for f in frames)
    return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''} [{where}]"


def _truth(shader: Shader, views, settings: Settings) -> np.ndarray:
    p = settings.protocol
    return ShaderProgram(shader.root).render_ss(views, p.spp_truth, SEEDS["ground_truth"],
                                                p.settings)


def _replace_all(spelled: Spelling, shader: Shader, views, settings: Settings) -> None:
    """Render 1 spp, 16 spp, the check render ('check') and the replace-all shader."""
    variants = {}
    try:
        root = bandlimit(shader.root, "all", settings.kernel, settings.widths).root
        variants["replace_all"] = ShaderProgram(root)
    except Exception as exc:  # a crash is a measurement: record it and go on
        spelled.crashes["replace_all"] = _crash(exc)
    ev = evaluate(shader, views, settings.check_protocol, timing=False, variants=variants)
    images = dict(ev.images)
    baseline = f"{settings.check_protocol.spp_baseline}spp"
    spelled.images.update({"1spp": images["1spp"], "16spp": images[baseline],
                           "check": images["truth"]})
    if "replace_all" in images:
        spelled.images["replace_all"] = images["replace_all"]


def _search(spelled: Spelling, shader: Shader, settings: Settings) -> np.ndarray | None:
    """The quick search's final shader on the training views; None if it crashed."""
    from clbl.ga.presets import preset
    from clbl.ga.search import run_search

    train = settings.view_list(settings.search_size)
    try:
        # the search's own ground truth only reports; the idiom's truth scores the result
        result = run_search(shader, preset(settings.search_preset), seed=settings.seed,
                            kernel=settings.kernel, show_progress=False,
                            protocol=settings.check_protocol, size=settings.search_size,
                            train_views=train, heldout_views=train[:1])
    except Exception as exc:
        spelled.crashes["search"] = _crash(exc)
        return None
    if result.training is None or result.heldout is None:
        spelled.crashes["search"] = _crash(RuntimeError("the search ended without evaluating "
                                                        "its result"))
        return None
    spelled.searched = {name: (ev.rmse["bl"], ev.rmse["1spp"]) for name, ev in (
        ("training", result.training), ("held-out", result.heldout))}
    return result.training.images["bl"]


def measure_idiom(idiom: str, settings: Settings = Settings(), search: bool = False,
                  root: Path = CORPUS, unfiltered: bool = True) -> IdiomResult:
    """Render and score every spelling of ``idiom`` (1 spp, 16 spp, the check render and
    replace-all; not with ``unfiltered`` False); with ``search`` also run the quick search on
    each (at ``settings.search_size``)."""
    views = settings.view_list()
    spellings, shaders = [], []
    for path in idioms(root)[idiom]:
        s = Spelling(idiom, spelling(path), path)
        shader = load_spelling(path)
        if unfiltered:
            _replace_all(s, shader, views, settings)
        spellings.append(s)
        shaders.append(shader)
    if unfiltered:
        truth = _truth(shaders[0], views, settings)
        spellings[0].images["truth"] = truth
        for s in spellings:
            for method in ("1spp", "16spp", "replace_all"):
                if method in s.images:
                    s.rmse[method] = rmse(s.images[method], truth)
    if search:
        search_views = settings.view_list(settings.search_size)
        search_truth = _truth(shaders[0], search_views, settings)
        for s, shader in zip(spellings, shaders):
            image = _search(s, shader, settings)
            if image is not None:
                s.images["search"] = image
                s.rmse["search"] = rmse(image, search_truth)
    for s in spellings:
        s.count_nonfinite()
    return IdiomResult(idiom, settings, spellings)
