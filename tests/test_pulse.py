"""A pulse train whose duty is a value of the frame (a uniform, a threshold moving with time):
[fract(g) ≥ d] band-limits exactly, as the piecewise algebra does for a constant d."""

from __future__ import annotations

import numpy as np
import pytest

from clbl.bandlimit.transform import bandlimit, candidates
from clbl.ir.evaluate import evaluate_ir
from clbl.lang.conventions import SourceOptions
from clbl.shader import from_source

BODY = """uniform float duty;
float shade(vec2 uv) {{
    vec2 p = vec2(0.8 * uv.x - 0.6 * uv.y, 0.6 * uv.x + 0.8 * uv.y);
    return {expr};
}}"""


def _inputs(n=400, seed=0):
    rng = np.random.default_rng(seed)
    s = rng.uniform(0.0, 0.4, n)
    t = rng.uniform(0.0, 0.4, n)
    return {"uv": rng.uniform(-3, 3, (n, 2)).astype(np.float32),
            "sigma": np.stack([s, t], 1).astype(np.float32),
            "sigma_st": (rng.uniform(-0.9, 0.9, n) * s * t).astype(np.float32)}


@pytest.mark.parametrize("expr, const", [
    ("step(duty, fract(p.x * 3.0))", "step({d}, fract(p.x * 3.0))"),
    ("fract(p.x * 3.0) < duty ? 0.8 : 0.1", "fract(p.x * 3.0) < {d} ? 0.8 : 0.1"),
    ("1.0 - step(fract(p.y * 2.0 + 0.25), duty)", "1.0 - step(fract(p.y * 2.0 + 0.25), {d})"),
])
@pytest.mark.parametrize("d", [0.3, 0.75, -0.2, 1.4])
@pytest.mark.parametrize("kernel", ["box", "tent", "gauss"])
def test_a_frame_duty_blurs_as_the_same_constant_does(expr, const, d, kernel):
    shader = from_source(BODY.format(expr=expr), "u.glsl",
                         SourceOptions(uniforms={"duty": (d,)}))
    fixed = from_source(BODY.format(expr=const.format(d=d)), "c.glsl")
    x = _inputs()
    # in [0, 1], the constant's is the piecewise algebra's exact blur (gradient widths: exact
    # for a function of one linear form, whatever the footprint's covariance); outside, the
    # comparison is constant, and so is its blur
    want = (evaluate_ir(bandlimit(fixed.root, "all", kernel, "gradient").root, x)
            if 0 <= d <= 1 else evaluate_ir(shader.root, x))
    got = evaluate_ir(bandlimit(shader.root, "all", kernel, "gradient").root, x)
    np.testing.assert_allclose(got, want, atol=2e-4)
    # at a zero footprint, the shader itself
    x["sigma"][:] = 0.0
    x["sigma_st"][:] = 0.0
    np.testing.assert_allclose(evaluate_ir(bandlimit(shader.root, "all", kernel).root, x),
                               evaluate_ir(shader.root, x), atol=1e-5)


@pytest.mark.parametrize("d", [0.3, 0.75])
@pytest.mark.parametrize("kernel", ["box", "tent", "gauss"])
def test_a_frame_duty_beside_a_piecewise_factor_keeps_its_own_blur(d, kernel):
    """A pulse train times a piecewise factor of the other axis: the piecewise subprogram does
    not take fract(g) − d in as one atom (it is no smooth function over the footprint), so the
    pulse keeps its exact blur, as the constant duty's product does.  (On a footprint that
    correlates the two factors' atoms the constant duty's product also takes the cross term,
    clbl.bandlimit.cross, which a product of two rules does not: compared where it is 0.)"""
    factor = "(0.7 + 0.3 * step(0.5, fract(p.y * 2.0)))"
    shader = from_source(BODY.format(expr=f"step(duty, fract(p.x * 3.0)) * {factor}"), "u.glsl",
                         SourceOptions(uniforms={"duty": (d,)}))
    fixed = from_source(BODY.format(expr=f"step({d}, fract(p.x * 3.0)) * {factor}"), "c.glsl")
    x = _inputs(seed=1)
    x["sigma"][:, 1] = x["sigma"][:, 0]  # (isotropic: the rotated atoms are independent)
    x["sigma_st"][:] = 0.0
    want = evaluate_ir(bandlimit(fixed.root, "all", kernel, "gradient").root, x)
    got = evaluate_ir(bandlimit(shader.root, "all", kernel, "gradient").root, x)
    np.testing.assert_allclose(got, want, atol=2e-4)


def test_the_duty_stays_a_uniform_of_the_band_limited_shader():
    from clbl.ir import nodes as N
    from clbl.ir.loops import walk_all

    shader = from_source(BODY.format(expr="step(duty, fract(p.x * 3.0))"), "u.glsl",
                         SourceOptions(uniforms={"duty": (0.4,)}))
    assert "cmp" in candidates(shader.root).values()
    root = bandlimit(shader.root, "all", "tent").root
    assert any(isinstance(e, N.Uniform) and e.name == "duty" for e in walk_all(root))
