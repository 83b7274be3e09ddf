"""Loops that stay loops (clbl.ir.loops): a counted loop of more iterations than
clbl.ir.elaborate.UNROLL_LIMITS[0] is one IR node whose body runs per iteration, and it computes
exactly what the same loop unrolled computes, in the numpy evaluator and the OpenCL render, with
its break, continue and return, its struct, array and integer state, nested in another loop.
(tests/test_language.py draws such loops against Mesa GL and validates their exports.)"""

from __future__ import annotations

import numpy as np
import pytest

from clbl.bandlimit.derivatives import Derivative
from clbl.ir import elaborate as E
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir
from clbl.ir.loops import walk_all
from clbl.render import ShaderProgram
from clbl import shader as shader_module
from clbl.shader import from_source

PROGRAMS = {
    "escape-with-break": """
vec2 csqr(vec2 a) { return vec2(a.x * a.x - a.y * a.y, 2.0 * a.x * a.y); }
float shade(vec2 uv) {
    vec2 c = uv * 0.4 - vec2(2.2, 1.6), z = vec2(0.0);
    float n = 0.0;
    for (int i = 0; i < 120; i++) {
        z = csqr(z) + c;
        if (length(z) > 8.0) break;
        n += 1.0;
    }
    return n / 120.0 + 0.01 * log(dot(z, z) + 1.0);
}""",
    "return-from-inside-a-helper's-loop": """
float march(vec2 ro, vec2 rd) {
    float t = 0.0;
    for (int i = 0; i < 100; i++) {
        vec2 p = ro + rd * t;
        float d = min(length(p - vec2(0.4, 0.1)) - 0.3, p.y + 0.6);
        if (d < 0.001) return t;
        t += d;
        if (t > 5.0) break;
    }
    return -1.0;
}
float shade(vec2 uv) {
    float t = march(vec2(-2.0, fract(uv.y * 0.2) - 0.5), normalize(vec2(1.0, 0.2 * sin(uv.x))));
    return t < 0.0 ? 0.0 : fract(t * 4.0);
}""",
    "nested-continue-struct-array": """
struct Acc { float s; vec2 q; };
float shade(vec2 uv) {
    Acc acc = Acc(0.0, vec2(0.0));
    float bins[3] = float[3](0.0, 0.0, 0.0);
    for (int j = 0; j < 70; j++) {
        if (j % 3 == 1) continue;
        float f = float(j) * 0.05;
        for (int k = 0; k < 66; k++) {
            if (float(k) > fract(uv.x * 0.3) * 60.0) break;
            acc.s += sin(uv.y * f + float(k) * 0.01) * 0.001;
        }
        acc.q += vec2(cos(f * uv.x), sin(f * uv.y)) * 0.01;
        bins[j % 3] += 0.01 * uv.x;
    }
    return fract(acc.s) + acc.q.x * 0.1 + bins[0] - bins[2];
}""",
    "integer-hash-rounds": """
uint mixbits(uint x) {
    for (int r = 0; r < 80; r++) {
        x ^= x >> 16u; x *= 0x7feb352du; x ^= x >> 15u; x += uint(r);
    }
    return x;
}
float shade(vec2 uv) {
    uvec2 c = uvec2(floor(uv * 2.0) + 64.0);
    return float(mixbits(c.x + 97u * c.y) & 1023u) / 1023.0;
}""",
    "float-counter-and-a-smooth-state": """
float shade(vec2 uv) {
    vec2 p = uv * 0.3;
    float acc = 0.0;
    for (float a = 0.0; a < 7.0; a += 0.1) {
        p = mat2(cos(0.03), sin(0.03), -sin(0.03), cos(0.03)) * p + vec2(0.01, 0.0);
        acc += 0.02 * sin(p.x * 3.0 + a);
    }
    return acc + 0.1 * p.y;
}""",
}

UV = (np.random.default_rng(7).uniform(-4.0, 12.0, (4096, 2))).astype(np.float32)


def _loops(root):
    return [e for e in walk_all(root) if isinstance(e, N.Loop)]


def _unrolled(text, monkeypatch):
    """The program unrolled, as the reference of its kept loops: without the recognizer of
    piecewise subprograms (the same values; on 4,620 unrolled comparisons it took 20 s)."""
    with monkeypatch.context() as m:
        m.setattr(E, "UNROLL_LIMITS", (10**6,))
        m.setattr(E, "MAX_NODES", 10**7)
        m.setattr(shader_module, "recognize", lambda root, first_site: (root, {}))
        return from_source(text)


@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_a_long_loop_stays_a_loop_and_computes_what_its_unrolling_does(name, monkeypatch):
    kept = from_source(PROGRAMS[name])
    unrolled = _unrolled(PROGRAMS[name], monkeypatch)
    assert _loops(kept.root) and not _loops(unrolled.root)
    assert len(walk_all(kept.root)) < len(walk_all(unrolled.root)) / 4
    inputs = {"uv": UV}
    want = evaluate_ir(unrolled.root, inputs)
    np.testing.assert_array_equal(evaluate_ir(kept.root, inputs), want)
    got = ShaderProgram(kept.root).evaluate(inputs)  # OpenCL: the lanes run until all stop
    np.testing.assert_allclose(got, want, atol=2e-5, equal_nan=True)


def test_the_derivative_through_a_kept_loop_is_the_unrolled_one(monkeypatch):
    """Forward mode through the loop: the derived loop carries each value's two derivatives."""
    text = PROGRAMS["float-counter-and-a-smooth-state"]
    kept, unrolled = from_source(text), _unrolled(text, monkeypatch)
    inputs = {"uv": UV[:512]}
    for axis in (0, 1):
        a = evaluate_ir(Derivative()(kept.root)[axis], inputs)
        b = evaluate_ir(Derivative()(unrolled.root)[axis], inputs)
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
        assert np.abs(b).max() > 0.01


SUPERSAMPLED_ESCAPE = """
float shade(vec2 uv) {
    float total = 0.0;
    for (int m = 0; m < 2; m++)
    for (int n = 0; n < 2; n++) {
        vec2 c = uv * 0.3 - vec2(2.0, 1.2) + vec2(float(m), float(n)) * 0.01;
        float x = 0.0, y = 0.0, l = 0.0;  // the state as two floats
        for (int i = 0; i < 256; i++) {
            float xn = x * x - y * y + c.x;
            y = 2.0 * x * y + c.y;
            x = xn;
            if (x * x + y * y > 65536.0) break;
            l += 1.0;
        }
        total += 0.5 + 0.5 * cos(3.0 + l * 0.15);
    }
    return total / 4.0;
}"""


def test_a_supersampled_escape_of_256_iterations_is_four_small_loops():
    """2×2 samples of a 256-iteration escape loop unrolled to 22,815 nodes, over the limit
    (MAX_NODES): kept, they are four loops of a few dozen nodes each."""
    shader = from_source(SUPERSAMPLED_ESCAPE)
    assert len(_loops(shader.root)) == 4
    assert len(walk_all(shader.root)) < 600


def test_a_shader_too_large_unrolled_keeps_its_shorter_loops(monkeypatch):
    """Loops of UNROLL_LIMITS[1] to [0] iterations unroll unless the shader then exceeds
    MAX_NODES: elaborated again, they stay loops too."""
    text = """
float shade(vec2 uv) {
    float v = 0.0;
    for (int i = 0; i < 40; i++) { v = fract(v * 1.7 + sin(uv.x + float(i)) * cos(uv.y)); }
    return v;
}"""
    assert not _loops(from_source(text).root)
    monkeypatch.setattr(E, "MAX_NODES", 200)
    assert len(_loops(from_source(text).root)) == 1


def test_a_loop_that_takes_screen_derivatives_unrolls():
    """fwidth inside the body is the footprint through that iteration: the loop unrolls, as
    clbl resolves derivatives on the unrolled program."""
    text = """
float shade(vec2 uv) {
    float v = 0.0;
    for (int i = 0; i < 80; i++) {
        float l = abs(fract(uv.x + float(i) * 0.1) - 0.5);
        v += smoothstep(fwidth(l), 0.0, l) * 0.01;
    }
    return v;
}"""
    assert not _loops(from_source(text).root)


NOISE_IN_A_LOOP = """
float shade(vec2 uv) {
    float v = 0.0;
    vec2 p = uv;
    for (int i = 0; i < 80; i++) {
        v += 0.01 * pnoise(p);
        p = p * 1.01 + vec2(0.3, 0.1);
    }
    return v;
}"""


def test_what_a_kept_loop_calls_is_printed_and_costed(monkeypatch):
    """The library functions a body calls (pnoise) were left out of the exports, which then
    failed to compile; the cost model counted the body once, not once an iteration."""
    from clbl.bandlimit.cost import shader_cost
    from clbl.export.forms import export_all
    from clbl.export.validate import check_all

    kept = from_source(NOISE_IN_A_LOOP)
    assert _loops(kept.root)
    files = export_all(kept.root, "noise in a loop", ("glsl", "hlsl", "wgsl"))
    assert all("pnoise" in text for name, text in files.items() if name.startswith("shade_bl."))
    assert len(check_all(files)) >= 3
    unrolled = _unrolled(NOISE_IN_A_LOOP, monkeypatch)
    assert 0.8 < shader_cost(kept.root) / shader_cost(unrolled.root) < 1.25
    np.testing.assert_allclose(ShaderProgram(kept.root).evaluate({"uv": UV}),
                               evaluate_ir(unrolled.root, {"uv": UV}), atol=2e-5)
