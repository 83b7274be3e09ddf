"""Property tests: the front end (parse + type check + elaborate, i.e. ``from_source``)
raises nothing but :class:`ShaderError`, and every ShaderError it raises is located.

Inputs, from :mod:`clbl.testing.fuzz`: (a) valid shaders (``shaders/*.glsl`` plus inline
ones) mutated at character, token and line level; (b) random streams of the language's
tokens and junk; (c) random programs shaped like the grammar, with random types and
extreme literals, so the type checker and the elaborator (constant folding, unrolling)
see many well-formed inputs; (d) deep nesting (fixed depths).  Any exception other than
ShaderError propagates and fails the test.

The generators take a ``random.Random``-like object; here it is hypothesis's, whose
answers are draws, so a failing input shrinks.  ``bench/fuzz.py`` runs the same
generators seeded, without hypothesis, at scale.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clbl.shader import from_source
from clbl.testing.fuzz import gen_mutate, gen_tokens, run_front_end, shader_corpus
from clbl.testing.programs import TypedProgram

ROOT = Path(__file__).resolve().parents[1]
FILENAME = "fuzz.glsl"

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy folding inf/nan

FUZZ = settings(max_examples=300, deadline=None, derandomize=False,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much])

CORPUS = shader_corpus(ROOT / "shaders")
RNG = st.randoms(use_true_random=False)


def front_end(source: str) -> None:
    """Run parse + check + elaborate; a ShaderError must be located, anything else escapes."""
    err, problem = run_front_end(source, FILENAME)
    assert problem is None, f"{problem}: {err!s}"


# --- (a) mutations of valid shaders ---------------------------------------------------------

@FUZZ
@given(st.builds(gen_mutate, RNG, st.just(CORPUS)))
def test_mutated_shaders_raise_only_shader_errors(source):
    front_end(source)


def test_corpus_is_valid():
    for source in CORPUS:
        from_source(source, FILENAME)


# --- (b) random token streams --------------------------------------------------------------

@FUZZ
@given(st.builds(gen_tokens, RNG))
def test_token_streams_raise_only_shader_errors(source):
    front_end(source)


# --- (c) random programs shaped like the grammar ------------------------------------------------

# Typed programs only (the bench adds loosely typed ones): most type-check, so these
# examples go on into the elaborator.
@FUZZ
@given(st.builds(lambda rng: TypedProgram(rng).program(), RNG))
def test_random_programs_raise_only_shader_errors(source):
    front_end(source)


# --- (d) deep nesting ------------------------------------------------------------------------

NESTINGS = {
    "parens": lambda n: "return " + "(" * n + "uv.x" + ")" * n + ";",
    "sum": lambda n: "return " + " + ".join(["uv.x"] * (n + 1)) + ";",
    "unary": lambda n: "return " + "-" * n + "uv.x;",
    "calls": lambda n: "return " + "sin(" * n + "uv.x" + ")" * n + ";",
    "blocks": lambda n: "{" * n + "}" * n + " return 0.0;",
    "ifs": lambda n: "if (uv.x > 0.0) " * n + "return 1.0; return 0.0;",
    "ternaries": lambda n: "return " + "uv.x > 0.5 ? 1.0 : " * n + "0.0;",
    "swizzles": lambda n: "return uv" + ".xy" * n + ".x;",
}


# Fixed depths rather than drawn ones: whether a RecursionError happens depends on the
# interpreter's stack, so shrinking towards the threshold would only report flakiness.
@pytest.mark.parametrize("depth", [1, 50, 300, 1000, 3000])
@pytest.mark.parametrize("shape", sorted(NESTINGS))
def test_deep_nesting_raises_only_shader_errors(shape, depth):
    front_end("float shade(vec2 uv)\n{\n    " + NESTINGS[shape](depth) + "\n}\n")


def test_generated_valid_shaders_go_through_the_whole_pipeline():
    # bench/fuzz.py --pipeline runs thousands; a few here keep every stage exercised
    from clbl.testing.pipeline import run_pipeline, valid_shaders

    gen = valid_shaders(seed=11)
    for _ in range(3):
        _, source = next(gen)
        out = run_pipeline(source, size=16, spp_truth=64)
        assert out.failed_stage is None, f"{out.failed_stage}: {out.error}\n{out.traceback}"
        assert set(out.seconds) == {"load", "bandlimit", "search", "export"}


def test_random_matrix_index_and_break_programs_agree_in_both_evaluators():
    """Generated programs with matrices, indexing, break and continue: the source interpreter
    (matrices as numpy arrays, break as a mask) and the elaborated IR (matrices as their
    columns, a computed index as a select, break as a condition on later writes) compute the
    same pixels, but where float32 rounding of a different order of
    operations is amplified (fract of a large value), which the 90% leaves room for."""
    import random

    import numpy as np

    from clbl.ir.evaluate import evaluate_ir
    from clbl.lang.interp import evaluate
    from clbl.shader import from_source
    from clbl.source.errors import ShaderError
    from clbl.testing.programs import TypedProgram

    rng = np.random.default_rng(0)
    inputs = {"uv": rng.uniform(-2, 2, (64, 2)).astype(np.float32),
              "time": np.full(64, 1.5, np.float32)}
    compared = 0
    for seed in range(200):
        source = TypedProgram(random.Random(seed)).program()
        if not any(word in source for word in ("mat", "[", "break", "continue", "uint", "ivec",
                                               "<<", ">>", "^", "~", "P(")) or any(
                word in source for word in ("dFdx", "dFdy", "fwidth")):  # (no interpreter's)
            continue
        try:
            shader = from_source(source, f"fuzz{seed}.glsl")
        except ShaderError:
            continue
        with np.errstate(all="ignore"):
            a = np.asarray(evaluate(shader.checked, inputs), np.float64)
            b = np.asarray(evaluate_ir(shader.root, inputs), np.float64)
        same = np.isclose(a, b, rtol=1e-3, atol=1e-3) | (np.isnan(a) & np.isnan(b))
        assert same.mean() >= 0.9, f"seed {seed}: {same.mean():.2f} agree\n{source}"
        compared += 1
    assert compared >= 10
