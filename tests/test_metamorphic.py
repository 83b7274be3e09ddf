"""The metamorphic corpus (tests/metamorphic/, listed by clbl.testing.metamorphic).

Three layers, cheapest first:

* every spelling parses, type-checks and elaborates, shaped like a suite shader;
* the spellings of an idiom agree *unfiltered* -- they compute the same function;
* they agree *band-limited*: each one's error within 5% of the best spelling's
  (the Generality issue); after the quick search too, in test_metamorphic_search.py (a file of
  its own, so that a parallel run gives it a worker of its own).  Strict xfail for exactly the (idiom, method) pairs of
  ``KNOWN_FAILING``, so a pair that starts passing must leave the list.

Unfiltered tolerance.  Every spelling is rendered with the same sample positions
(the protocol's seeds), so two spellings of one function differ only where a sample
lands within float rounding of an edge and is classified differently (``x < c`` vs
``x <= c``, ``mod(uv, 0.1) * 10`` vs ``fract(10 uv)``, a 2*pi constant).  In a
64-sample check render such a flip moves its pixel by 1/64 of the contrast, so
RMSE <= 1e-3 over 5 x 48 x 48 pixels allows ~47 flipped samples of full contrast
among ~737,000; the corpus's worst spelling stays below 8e-4.  A spelling that is
really different -- an edge moved on a fraction q of the plane's samples -- scores
about sqrt(q / 64): q = 1e-4 already exceeds the bound, a 1% shift of an edge by 12x.
The 1-spp renders must agree to 1e-3 on all but 0.2% of the pixels (23 of 11,520;
none differ in the corpus today): rounding flips are rare single samples, a wrong
spelling moves whole stretches of edge.
"""

from __future__ import annotations

import functools
import math

import pytest

from clbl.lang import ShaderError
from clbl.lang.parser import parse_file
from clbl.lang.typecheck import check
from clbl.testing import metamorphic as M

IDIOMS = M.idioms()
SPELLINGS = [pytest.param(path, id=f"{idiom}/{M.spelling(path)}")
             for idiom, paths in IDIOMS.items() for path in paths]
SETTINGS = M.Settings(size=48, spp_truth=1024, spp_check=64)
MIN_SPELLINGS = 5


@functools.cache
def measured(idiom: str, search: bool = False) -> M.IdiomResult:
    return M.measure_idiom(idiom, SETTINGS, search=search)


def agreement_cases(method: str):
    """One case per idiom, a strict xfail where ``(idiom, method)`` is known to fail."""
    cases = []
    for idiom in IDIOMS:
        marks = [pytest.mark.xfail(strict=True, reason="in KNOWN_FAILING")] \
            if M.known_failing(idiom, method) else []
        cases.append(pytest.param(idiom, marks=marks, id=idiom))
    return cases


# -- the corpus itself -------------------------------------------------------------------

def test_corpus_has_every_suite_shader_and_enough_spellings():
    assert set(M.SUITE) <= set(IDIOMS)
    assert len(IDIOMS) - len(M.SUITE) >= 10
    short = {idiom: len(paths) for idiom, paths in IDIOMS.items() if len(paths) < MIN_SPELLINGS}
    assert not short, f"idioms with fewer than {MIN_SPELLINGS} spellings: {short}"


@pytest.mark.parametrize("idiom", M.SUITE)
def test_suite_spelling_is_the_suite_shader(idiom):
    """The first spelling of a suite idiom is ``shaders/<idiom>.glsl`` itself, so the
    rewrites are compared with the shader the suite measures."""
    assert IDIOMS[idiom][0] == M.SUITE_SHADERS / f"{idiom}.glsl"
    assert M.spelling(IDIOMS[idiom][0]) == M.SUITE_SPELLING
    assert not (M.CORPUS / idiom / f"{M.SUITE_SPELLING}.glsl").exists()  # no copy to drift


def test_known_failing_names_real_idioms_and_methods():
    for idiom, method in M.KNOWN_FAILING:
        assert idiom in IDIOMS, idiom
        assert method in M.METHODS, method


@pytest.mark.parametrize("path", SPELLINGS)
def test_spelling_checks(path):
    """Parses and type-checks; a grey or RGB function of uv alone; opens with a comment
    saying what it computes.  (Elaboration and everything after it: the next tests.)"""
    try:
        checked = check(parse_file(path))
    except ShaderError as exc:
        pytest.fail(str(exc))
    assert checked.output in ("float", "vec3")
    assert checked.inputs == ("uv",)
    assert path.read_text().startswith("// "), "a spelling starts with a comment"


# -- the same function, unfiltered --------------------------------------------------------

@pytest.mark.parametrize("idiom", list(IDIOMS))
def test_spellings_agree_unfiltered(idiom):
    result = measured(idiom)
    bad = {name: a for name, a in result.unfiltered().items() if not a.ok}
    assert not bad, (f"{idiom}: spellings that compute another function than "
                     f"{result.reference.name}: {bad}")


# -- the same band-limited result ---------------------------------------------------------

def _assert_agree(result: M.IdiomResult, method: str):
    outliers = result.outliers(method)
    crashes = {s.name: s.crashes[method] for s in result.spellings if method in s.crashes}
    errors = {k: round(v, 5) for k, v in result.errors(method).items()}
    assert not outliers and not crashes, (
        f"{result.idiom} {method}: spellings beyond {1 + M.TOLERANCE:.2f}x the best RMSE "
        f"{result.best(method):.5f}: { {k: round(v, 2) for k, v in outliers.items()} }; "
        f"crashes: {crashes}; all: {errors}")


@pytest.mark.metamorphic
@pytest.mark.parametrize("idiom", agreement_cases("replace_all"))
def test_spellings_bandlimit_alike(idiom):
    """Replace-all, tent kernel, dataflow widths: within TOLERANCE of the best spelling."""
    result = measured(idiom)
    assert math.isfinite(result.best("replace_all"))
    _assert_agree(result, "replace_all")
