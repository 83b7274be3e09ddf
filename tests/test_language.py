"""The constructs shaders are written with: void functions, out and inout parameters, globals
the functions change, uniforms, prototypes, precision statements and qualifiers.  Each program
computes the same pixels in clbl's three evaluators (the source interpreter, the IR's numpy
evaluator, the OpenCL render) as in Mesa GL compiling the same source."""

from __future__ import annotations

import numpy as np
import pytest

from clbl.ir.evaluate import evaluate_ir
from clbl.lang.conventions import SourceOptions
from clbl.lang.interp import evaluate
from clbl.shader import from_source
from clbl.testing.glharness import canvas_uv, clbl_pixels, gl_pixels

W, H = 24, 16
HEAD = "#version 330\nuniform vec2 u_resolution;\nuniform float u_time;\nout vec4 colour;\n"

PROGRAMS = {
    "out-and-inout": """
void split(vec2 p, out float a, inout float b)
{
    a = fract(p.x * 3.0);
    b = b * 0.5 + p.y;
}
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    float a, b = 0.25;
    split(st, a, b);
    colour = vec4(a, b, 0.0, 1.0);
}""",
    "out-to-a-swizzle": """
void rot(vec2 p, out vec2 q) { q = vec2(-p.y, p.x); }
void main()
{
    vec3 c = vec3(0.0);
    rot(gl_FragCoord.xy / u_resolution, c.zx);
    colour = vec4(c, 1.0);
}""",
    "early-return-writes": """
void paint(vec2 st)
{
    if (st.x > 0.5) {
        colour = vec4(1.0, 0.2, 0.1, 1.0);
        return;
    }
    colour = vec4(0.0, st.y, 0.5, 1.0);
    if (st.y < 0.3)
        return;
    colour.b = 1.0;
}
void main() { paint(gl_FragCoord.xy / u_resolution); }""",
    "out-parameter-after-a-return": """
float band(float x, out float edge)
{
    edge = 0.0;
    if (x < 0.4)
        return 0.25;
    edge = smoothstep(0.4, 0.6, x);
    return 0.75;
}
void main()
{
    float e;
    float v = band(gl_FragCoord.x / u_resolution.x, e);
    colour = vec4(v, e, 0.0, 1.0);
}""",
    "globals-changed-by-helpers": """
float total = 0.0;
vec2 st;
void add(float w) { total += w * fract(st.x * 4.0 + w); }
void main()
{
    st = gl_FragCoord.xy / u_resolution;
    for (int i = 0; i < 3; i++)
        add(float(i) + 1.0);
    if (st.y > 0.5)
        add(0.5);
    colour = vec4(vec3(total / 7.0), 1.0);
}""",
    "a-callee-after-the-caller-returned": """
float hits = 0.0;
void count() { hits += 1.0; }
void visit(vec2 st)
{
    if (st.x < 0.25)
        return;
    count();
    if (st.y < 0.5)
        return;
    count();
}
void main()
{
    visit(gl_FragCoord.xy / u_resolution);
    colour = vec4(hits / 2.0, 0.0, 0.0, 1.0);
}""",
    "prototypes-precision-and-qualifiers": """
precision highp float;
highp float wave(const in float x);
void main()
{
    mediump vec2 st = gl_FragCoord.xy / u_resolution;
    colour = vec4(wave(st.x), wave(st.y + u_time), 0.0, 1.0);
}
highp float wave(const in float x) { return 0.5 + 0.5 * sin(6.2831853 * x); }""",
    "overloads": """
float wave(float x) { return 0.5 + 0.5 * sin(x); }
float wave(vec2 p) { return wave(p.x * 9.0) * wave(p.y * 7.0); }
vec3 wave(vec3 c, float k) { return c * k; }
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    colour = vec4(wave(vec3(1.0, 0.5, 0.25), wave(st)), 1.0) + vec4(wave(1), 0.0, 0.0, 0.0);
}""",
    "a-global-initialized-from-uniforms": """
uniform float u_scale = 5.0;
float k = u_scale * 0.5 + 1.0;
void main()
{
    vec2 st = gl_FragCoord.xy / u_resolution;
    colour = vec4(step(0.5, fract(st * k)), 0.0, 1.0);
}""",
}


@pytest.fixture(scope="module")
def gl_context():
    import moderngl

    ctx = moderngl.create_standalone_context(backend="egl")
    yield ctx
    ctx.release()


@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_every_evaluator_agrees_with_gl(name, gl_context):
    text = HEAD + PROGRAMS[name]
    shader = from_source(text, f"{name}.frag", SourceOptions(canvas=(W, H)))
    assert shader.source.convention == "glsl"
    got = clbl_pixels(shader, W, H)
    want = gl_pixels(shader, text, W, H, ctx=gl_context)
    np.testing.assert_allclose(got, want, atol=1e-3)
    # the source interpreter and the IR's numpy evaluator, on the same pixels
    ys, xs = np.mgrid[0:H, 0:W] + 0.5
    inputs = {"uv": canvas_uv(shader, xs.ravel() / W, ys.ravel() / H),
              "time": np.full(W * H, 2.0, np.float32)}
    interp = np.asarray(evaluate(shader.checked, inputs)).reshape(H, W, -1)
    ir = np.asarray(evaluate_ir(shader.root, inputs)).reshape(H, W, -1)
    np.testing.assert_allclose(interp, want, atol=1e-3)
    np.testing.assert_allclose(ir, want, atol=1e-3)


def test_writes_after_a_return_that_every_pixel_took_are_dead_code():
    shader = from_source(HEAD + "void main() { colour = vec4(1.0); return; colour = vec4(0.0); }",
                         "dead.frag")
    assert shader.source.alpha == 1.0
    from clbl.ir.elaborate import constant_value

    assert constant_value(shader.root) == (1.0, 1.0, 1.0)
