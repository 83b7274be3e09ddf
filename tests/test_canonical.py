"""Canonical forms (clbl/ir/canonical.py): each rule's normal form, candidate sites kept at the
user's source, and the rewritten program computing what the shader computes.

Two spellings are compared with their site numbers erased (sites number source positions,
which differ between spellings by construction)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from clbl.ir import nodes as N
from clbl.ir.canonical import REWRITTEN, canonicalize
from clbl.ir.elaborate import elaborate
from clbl.ir.evaluate import evaluate_ir
from clbl.ir.mapper import IdentityMapper, walk
from clbl.shader import from_source


class _NoSites(IdentityMapper):
    def _dispatch(self, expr):
        out = super()._dispatch(expr)
        if getattr(out, "site", None) is not None:
            out = dataclasses.replace(out, site=None)
            self._memo[id(expr)] = out
        return out


def canon(body: str, ret: str = "float") -> N.Expr:
    shader = from_source(f"{ret} shade(vec2 uv) {{ {body} }}")
    return _NoSites()(canonicalize(elaborate(shader.checked)))


SAME = {  # rule: spellings whose canonical IR is one
    "comparison as a difference": ["return fract(uv.s) < 0.5 ? 1.0 : 0.0;",
                                   "return 0.5 > fract(uv.s) ? 1.0 : 0.0;",
                                   "return !(fract(uv.s) >= 0.5) ? 1.0 : 0.0;",
                                   "if (fract(uv.s) >= 0.5) return 0.0; return 1.0;",
                                   "return float(fract(uv.s) < 0.5);",
                                   "return 1.0 - step(0.5, fract(uv.s));"],
    "step as a select": ["return step(fract(uv.s), 0.5);",
                         "return fract(uv.s) <= 0.5 ? 1.0 : 0.0;",
                         "return 1.0 - (fract(uv.s) > 0.5 ? 1.0 : 0.0);"],
    "1 - step": ["return 1.0 - step(uv.s, uv.t);", "return uv.s > uv.t ? 1.0 : 0.0;"],
    "conditions as nested selects": [
        "return fract(uv.s) < 0.5 && fract(uv.t) < 0.5 ? 1.0 : 0.0;",
        "if (fract(uv.s) < 0.5) { if (fract(uv.t) < 0.5) return 1.0; } return 0.0;"],
    "a sentinel compared as the condition it stands for": [
        "float h = fract(uv.s) < 0.5 ? uv.t : -1.0; return h > -1.0 ? 1.0 : 0.0;",
        "return fract(uv.s) < 0.5 && uv.t > -1.0 ? 1.0 : 0.0;",
        "if (fract(uv.s) < 0.5) { if (uv.t > -1.0) return 1.0; } return 0.0;"],
    "a select under its own condition": [
        "float v = fract(uv.s) < 0.5 ? uv.t : 7.0; return fract(uv.s) < 0.5 ? v : 3.0;",
        "float v = fract(uv.s) >= 0.5 ? 7.0 : uv.t; return fract(uv.s) < 0.5 ? v : 3.0;",
        "return fract(uv.s) < 0.5 ? uv.t : 3.0;"],
    "square": ["return pow(fract(uv.s) - 0.5, 2.0);",
               "float d = fract(uv.s) - 0.5; return d * d;"],
    "abs": ["return max(uv.s, -uv.s);", "return max(-1.0 * uv.s, uv.s);", "return abs(uv.s);",
            "return sqrt(uv.s * uv.s);", "return length(uv.s);"],
    "length": ["return sqrt(uv.s * uv.s + uv.t * uv.t);", "return length(uv);",
               "return distance(uv, vec2(0.0));"],
    "negation": ["return -(-uv.s) + (0.0 - uv.t);", "return uv.s - uv.t;"],
    "saturate": ["return clamp(uv.s, 0.0, 1.0);", "return saturate(uv.s);"],
    "saturate of a sign as a step": ["return saturate(sign(0.2 - fract(uv.s)));",
                                     "return clamp(sign(0.2 - fract(uv.s)), 0.0, 1.0);",
                                     "return fract(uv.s) < 0.2 ? 1.0 : 0.0;"],
    "min and max in comparisons": ["return min(uv.s, uv.t) < 0.3 ? 1.0 : 0.0;",
                                   "return uv.s < 0.3 || uv.t < 0.3 ? 1.0 : 0.0;"],
    "abs against a constant": ["return abs(uv.s) < 0.3 ? 1.0 : 0.0;",
                               "return uv.s < 0.3 && -uv.s < 0.3 ? 1.0 : 0.0;"],
    "length in a comparison": ["return length(uv - vec2(0.5)) < 0.3 ? 1.0 : 0.0;",
                               "return distance(uv, vec2(0.5)) < 0.3 ? 1.0 : 0.0;",
                               "vec2 d = uv - vec2(0.5); return dot(d, d) < 0.09 ? 1.0 : 0.0;"],
    "int parity": ["int k = int(floor(uv.s)) + int(floor(uv.t)); return k % 2 == 0 ? 1.0 : 0.0;",
                   "return mod(trunc(floor(uv.s)) + trunc(floor(uv.t)), 2.0) == 0.0 ? 1.0 : 0.0;"],
    # (a step of the sawtooth would be blurred, and 1 is what the shader is at every pixel)
    "a comparison the bounds decide": ["return step(-0.2, fract(uv.s)) * uv.t;",
                                       "return fract(uv.s) >= 0.0 ? uv.t : 0.0;",
                                       "return sin(uv.s) > 1.5 ? 0.0 : uv.t;",
                                       "return uv.t;"],
    "vectors scalarized": ["vec2 q = step(0.5, fract(uv * 0.5)); return q.x + q.y;",
                           "return step(0.5, fract(uv.x * 0.5)) + step(0.5, fract(uv.y * 0.5));"],
}


@pytest.mark.parametrize("rule", SAME)
def test_spellings_reach_one_canonical_ir(rule):
    roots = [canon(body) for body in SAME[rule]]
    for body, root in zip(SAME[rule][1:], roots[1:]):
        assert root == roots[0], (rule, body)


def test_scaled_comparisons_reach_one_piecewise_form():
    # not one IR (the difference is never rescaled: integer-valued ones must keep their
    # exact zeros), but one function of uv.s for the piecewise algebra
    forms = []
    for body in ("return 2.0 * fract(uv.s) < 1.0 ? 1.0 : 0.0;",
                 "return fract(uv.s) < 0.5 ? 1.0 : 0.0;", "return 1.0 - step(0.5, fract(uv.s));"):
        root = from_source(f"float shade(vec2 uv) {{ {body} }}").root
        forms.append(next(e.form for e in walk(root) if isinstance(e, N.Piecewise)))
    assert forms[0] == forms[1] == forms[2]


def test_integer_valued_comparisons_keep_their_zeros():
    # (k % 3) <= 1 with k = floor(x): the difference is 0 on whole intervals
    shader = from_source("float shade(vec2 uv){ vec2 q = vec2(uv.y, uv.x);"
                         " return step(float(int(floor(q.y)) % 3), 1.0); }")
    uv = np.stack([np.linspace(-9, 9, 1801), np.zeros(1801)], 1).astype(np.float32)
    k = np.floor(uv[:, 0]).astype(int)
    want = (1.0 >= np.fmod(k, 3)).astype(np.float32)
    np.testing.assert_array_equal(evaluate_ir(shader.root, {"uv": uv}), want)


def test_rewritten_builtins_never_survive():
    root = canon("return step(uv.s, uv.t) + step(0.3, fract(uv.s)) * step(uv.t, 0.2);")
    assert not {e.fn for e in walk(root) if isinstance(e, N.Call)} & REWRITTEN


def test_exact_values_are_kept_where_they_matter():
    # sign(0) = 0 and mod's value on constant pieces matter on whole intervals: not rewritten
    root = canon("return sign(mod(floor(uv.s), 2.0)) + mod(floor(uv.t), 3.0);")
    assert {"sign", "mod"} <= {e.fn for e in walk(root) if isinstance(e, N.Call)}


def test_sites_stay_at_the_source():
    shader = from_source("float shade(vec2 uv) {\n  float a = pow(uv.s, 2.0);\n"
                         "  return max(a, -a) + (uv.t > 0.5 ? 1.0 : 0.0);\n}")
    sites = dict(shader.sites)
    kinds = {sites[i].builtin: sites[i].span.line for i in sites}
    assert kinds["pow"] == 2 and kinds["max"] == 3 and kinds["cmp"] == 3
    rewritten = {e.site: e for e in walk(shader.root) if getattr(e, "site", None) is not None}
    pow_site = next(i for i, s in sites.items() if s.builtin == "pow")
    square = rewritten[pow_site]  # pow(x, 2) is the square candidate x·x at the pow's site
    assert isinstance(square, N.Op) and square.op == "mul" and square.args[0] is square.args[1]


CORPUS = [
    "return fract(uv.s) < 0.5 ? sin(uv.t) : cos(uv.t);",
    "vec2 p = uv * 3.0; if (length(p) < 1.0 || p.x > p.y) return p.x; return -p.y;",
    "float x = 0.0; for (int i = 0; i < 4; i++) { x += step(0.25 * float(i), fract(uv.s)); }"
    " return x;",
    "bool a = fract(uv.s) < 0.5; bool b = fract(uv.t) < 0.5; return a != b ? 1.0 : 0.0;",
    "return pow(abs(uv.s), 3.0) + min(uv.t, -uv.t) + clamp(uv.s, 0.0, 1.0);",
    "return 1.0 - step(uv.s, 0.3) * 2.0 + float(uv.t >= uv.s);",
    # int arithmetic computed in float, with C's % and int() truncating toward zero
    "int k = int(floor(2.0 * uv.s)) + int(floor(uv.t)) - 3; "
    "return k % 2 == 0 ? float(k % 3) : float(k / 2) + float(abs(k));",
    "return min(uv.s, uv.t) < 0.3 || max(uv.s, -uv.t) >= 1.0 ? 1.0 : 0.0;",
    "return abs(uv.s - 1.0) < 0.5 ? length(uv) : distance(uv, vec2(1.0, 2.0));",
    "return sign(sin(uv.s * 3.0) * cos(uv.t)) + (uv.s * uv.t > 0.0 ? 1.0 : 0.0);",
    "return sqrt(dot(uv, uv)) < 1.5 ? sqrt(uv.s * uv.s) : 0.0;",
]


@pytest.mark.parametrize("body", CORPUS)
def test_canonical_ir_computes_the_shader(body):
    shader = from_source(f"float shade(vec2 uv) {{ {body} }}")
    rng = np.random.default_rng(2)
    uv = rng.uniform(-4, 4, (4096, 2)).astype(np.float32)
    original = evaluate_ir(elaborate(shader.checked), {"uv": uv})
    canonical = evaluate_ir(canonicalize(elaborate(shader.checked)), {"uv": uv})
    np.testing.assert_allclose(canonical, original, atol=1e-5, rtol=1e-5)


def test_nested_exclusive_ors_stay_polynomial():
    """Twice the terms cost less than 2^5 times the work (Python calls): polynomial, where an
    expansion into every combination of the terms would cost 2^6 times as much."""
    from clbl.testing.tools import python_calls

    def xor(n):
        terms = " != ".join(f"(fract(uv.s * {k}.0) < 0.5)" for k in range(1, n + 1))
        return python_calls(lambda: canon(f"return ({terms}) ? 1.0 : 0.0;"))
    xor(2)  # (the caches, once)
    (few, _), (many, root) = xor(6), xor(12)
    assert many / few < 2 ** 5, (few, many)
    assert len(walk(root)) < 5000


def test_fract_and_mix_spellings_share_dataflow_widths():
    from clbl.bandlimit.widths import Dataflow

    sigma = {"uv": np.zeros((1, 2), np.float32), "sigma": np.array([[0.01, 0.03]], np.float32)}
    widths = []
    for body in ("return step(0.5, fract(3.0 * uv.s) + uv.t);",
                 "float p = 3.0 * uv.s; return step(0.5, p - floor(p) + uv.t);",
                 "float p = 3.0 * uv.s; return step(0.5, (p - (floor(p) + 0.5)) + 0.5 + uv.t);"):
        root = canon(body)
        widths.append(float(evaluate_ir(Dataflow()(root.cond.args[0]), sigma)[0]))
    np.testing.assert_allclose(widths, widths[0], rtol=1e-6)


def test_long_chains_of_early_returns_do_not_recurse():
    """A loop with an early return unrolls to a chain of ||, one per iteration: select() took
    it apart recursively and a 1200-iteration loop hit Python's recursion limit (the pipeline
    fuzz found a 4095-iteration one); the chain is now flattened iteratively."""
    from clbl.shader import from_source

    source = ("float shade(vec2 uv) {\n"
              "    for (int i = 0; i < 1200; i++) {\n"
              "        if (uv.x > 0.5 && uv.y > float(i) * 0.001) return 1.0;\n"
              "    }\n"
              "    return 0.0;\n}\n")
    shader = from_source(source, "deep.glsl")
    uv = np.array([[0.7, 0.3], [0.3, 0.9], [0.9, -0.5]])
    np.testing.assert_array_equal(evaluate_ir(shader.root, {"uv": uv}), [1.0, 0.0, 0.0])


ESCAPE = """float shade(vec2 uv)
{{
    vec2 z = vec2(0.0), c = uv * 3.0 - 2.0;
    float i;
    for (i = 0.0; i < {n}.0; ++i) {{
        z = vec2(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y) + c;
        if (dot(z, z) > 4.0) break;
    }}
    return i / {n}.0;
}}
"""


def test_a_loop_that_breaks_grows_the_ir_linearly():
    """Every write after a break is a select on the loop's break mask, an || chain one term
    longer each iteration: written out as one select a term, the IR would be quadratic in the
    iterations (12,826 canonical nodes at 60 for a Mandelbrot that were 3,482 at 30)."""
    counts = [len(walk(from_source(ESCAPE.format(n=n), "escape.glsl").root)) for n in (32, 64)]
    assert counts[1] < 2.2 * counts[0], counts
    # and the value is the loop's: the iteration where |z| passed 2
    shader = from_source(ESCAPE.format(n=64), "escape.glsl")
    uv = np.array([[0.1, 0.5], [0.9, 0.6], [0.5, 0.5]], np.float32)
    got = evaluate_ir(shader.root, {"uv": uv})
    want = []
    for s, t in uv.astype(np.float64):
        z, c, i = 0j, complex(s * 3 - 2, t * 3 - 2), 0
        while i < 64:
            z = z * z + c
            if abs(z) ** 2 > 4:
                break
            i += 1
        want.append(i / 64)
    np.testing.assert_allclose(got, want, atol=1e-6)


def test_a_long_loop_needs_no_deep_recursion():
    """400 iterations of a while loop that breaks per pixel, and a 300-step march whose every
    step reads the last: elaboration, hashing and the termination test walk without Python
    recursion (its limit is 1000 frames; the loops failed at 320 and at the hash)."""
    march = """float shade(vec2 uv)
{
    float t = 0.0;
    for (int i = 0; i < 300; i++) {
        float d = length(vec2(uv.x, t) - vec2(0.5, 3.0)) - 0.4;
        if (d < 0.001) break;
        t += d * 0.5;
    }
    return t;
}
"""
    escape = ESCAPE.format(n=400).replace("for (i = 0.0; i < 400.0; ++i)",
                                            "i = 0.0;\n    while (i < 400.0 && dot(z, z) <= 4.0)")
    escape = escape.replace("        if (dot(z, z) > 4.0) break;\n", "        i += 1.0;\n")
    for source in (march, escape):
        shader = from_source(source, "long.glsl")
        value = evaluate_ir(shader.root, {"uv": np.array([[0.5, 0.1], [0.2, 0.9]], np.float32)})
        assert np.all(np.isfinite(value))
