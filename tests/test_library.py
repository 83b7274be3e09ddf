"""The device library (clbl/library): one description of each function, printed to OpenCL, GLSL,
HLSL and WGSL, and every print equal to the numpy float64 references.

OpenCL is held to numpy in tests/test_primitives.py.  Here the scalar targets are: GLSL rendered
with moderngl (Mesa llvmpipe, EGL) into an RGBA32F framebuffer, one fragment per (x, w) sample;
WGSL run as a compute shader by wgpu on Mesa's lavapipe Vulkan driver; HLSL compiled to SPIR-V
by glslangValidator's HLSL front end (``-D -V``) and run by the same wgpu device.  The grids are
tests/test_primitives.py's.  glslangValidator, EGL and lavapipe are required (``make test``
installs them): these tests fail, never skip, when one is missing.
"""

from __future__ import annotations

import math
import re
import subprocess

import numpy as np
import pytest

from clbl.bandlimit.primitives import PRIMITIVES
from clbl.codegen.functions import library_source
from clbl.codegen.glsl import GLSLTarget
from clbl.codegen.hlsl import HLSLTarget
from clbl.codegen.opencl import OpenCLTarget
from clbl.codegen.wgsl import WGSLTarget
from clbl.library import FUNCTIONS, INTRINSICS, closure
from clbl.library.primitives import function_name
from clbl.testing.tools import require_tool

from test_primitives import POWERS, SWITCHES, WIDTHS, X  # noqa: E402  (the same grids)

ALL = list(PRIMITIVES.values())
IDS = list(PRIMITIVES)
TARGETS = {"opencl": OpenCLTarget, "glsl": GLSLTarget, "hlsl": HLSLTarget, "wgsl": WGSLTarget}
X_FRACT = np.concatenate([X, np.linspace(-200, 200, 2001), np.arange(-200.0, 201.0, 0.5)])
W_GRID = np.array([0.0] + WIDTHS + SWITCHES)
ERF = ["clbl_cdf", "clbl_erf", "clbl_erfc"]  # (one argument each; erf and erfc last)


def _cases():
    """(function name, primitive, n) of every function evaluated: each primitive (pown at every
    exponent of POWERS), then Φ alone, erf and erfc."""
    cases = [(p.device_name(n), p, n) for p in ALL for n in (POWERS if p.extra_int_arg else [None])]
    return cases + [(name, None, None) for name in ERF]


CASES = _cases()
NAMES = [c[0] for c in CASES]


def _call(name: str) -> str:
    return f"{name}(x)" if name in ERF else f"{name}(x, w)"


# ---- the registry ----------------------------------------------------------------------

def test_every_primitive_has_one_library_function():
    for p in ALL:
        for n in POWERS if p.extra_int_arg else [None]:
            name = p.device_name(n)
            assert name in FUNCTIONS and FUNCTIONS[name].params == ("x", "w")
            assert name == (f"clbl_bl_pown{n}_{p.kernel}" if n is not None else f"clbl_bl_{p.name}")
    with pytest.raises(ValueError, match="frac_box"):
        function_name("frac_box")
    with pytest.raises(ValueError, match="constant exponent"):
        function_name("pown_tent")


def test_intrinsics_are_spelled_or_defined_on_every_target():
    for i in INTRINSICS.values():
        assert set(i.spellings) == set(TARGETS), i.name
        for target, spelled in i.spellings.items():
            assert spelled is not None or i.fallback in FUNCTIONS, (i.name, target)


@pytest.mark.parametrize("target", TARGETS)
def test_closure_puts_callees_first(target):
    order = closure(NAMES if target != "opencl" else NAMES[:-2], target)
    assert len(order) == len(set(order))
    for i, name in enumerate(order):
        for callee in FUNCTIONS[name].calls:
            resolved = callee if callee in FUNCTIONS else INTRINSICS[callee].fallback
            if callee in INTRINSICS and INTRINSICS[callee].spellings[target] is not None:
                continue
            assert order.index(resolved) < i, (name, callee)
    # OpenCL spells Φ with its lane erfc; the shading languages bring the library's erfc
    assert ("clbl_erfc" in order) == (target != "opencl")


@pytest.mark.parametrize("target", list(TARGETS))
def test_a_lazy_select_computes_each_side_in_a_branch_of_its_own(target):
    """The Gaussian fract's two forms (near: three steps' CDFs; far: the Fourier series, one
    exp, sin and cos) each run only where a pixel takes it: two branches, the series' sine in
    the first and the steps' CDF in the second, none outside them."""
    text = library_source(["clbl_bl_fract_gauss"], TARGETS[target]())
    body = text[text.rindex("clbl_bl_fract_gauss("):]
    branches = [m.start() for m in re.finditer(r"\bif \(|\bif\(", body)]
    assert len(branches) == 2, body
    first, second = body[branches[0]:branches[1]], body[branches[1]:]
    assert "sin(" in first and "sin(" not in body[:branches[0]] + second
    assert "clbl_cdf(" in second and "clbl_cdf(" not in body[:branches[0]] + first


def test_a_lazy_select_evaluates_as_a_select():
    from clbl.ir import nodes as N
    from clbl.ir.evaluate import evaluate_ir
    from clbl.library import dsl

    x = dsl.X(N.Input("uv", "vec2")).e
    s = dsl.X(N.Swizzle(x, (0,), "float"))
    lazy = dsl.lazy(s < 0.25, dsl.sin(s), dsl.exp(s))
    uv = np.linspace(-1, 1, 41, dtype=np.float32)
    got = evaluate_ir(lazy.e, {"uv": np.stack([uv, uv], 1)})
    np.testing.assert_array_equal(got, np.where(uv < 0.25, np.sin(uv), np.exp(uv)))


@pytest.mark.parametrize("target", ["glsl", "hlsl", "wgsl"])
def test_prints_are_ascii_and_suffix_free(target):
    text = library_source(NAMES, TARGETS[target]())
    assert text.isascii() and "double" not in text
    if target == "wgsl":
        assert "?" not in text  # WGSL has no ternary: selects
    assert not re.search(r"\d[fF]\b", text), "no float suffixes"


# ---- validation ------------------------------------------------------------------------

HEADERS = {
    "330": "#version 330 core\n",
    "300es": "#version 300 es\nprecision highp float;\nprecision highp int;\n",
}


def _glsl_main() -> str:
    cases = "\n".join(f"        case {i}: r = {_call(name)}; break;" for i, name in enumerate(NAMES))
    return (
        "uniform sampler2D samples;\nuniform int id;\nout vec4 color;\n"
        "void main()\n{\n"
        "    vec2 xw = texelFetch(samples, ivec2(gl_FragCoord.xy), 0).xy;\n"
        "    float x = xw.x, w = xw.y, r = 0.0;\n"
        f"    switch (id) {{\n{cases}\n    }}\n"
        "    color = vec4(r, x, w, 1.0);\n}\n")


def _glsl_source(version: str) -> str:
    return HEADERS[version] + library_source(NAMES, GLSLTarget()) + "\n" + _glsl_main()


def _wgsl_source() -> str:
    cases = "\n".join(f"        case {i}u: {{ r = {_call(name)}; }}" for i, name in enumerate(NAMES))
    return (library_source(NAMES, WGSLTarget()) + """
@group(0) @binding(0) var<storage, read> clbl_in: array<f32>;
@group(0) @binding(1) var<storage, read_write> clbl_out: array<f32>;
@group(0) @binding(2) var<uniform> clbl_par: vec4<u32>;
@compute @workgroup_size(64)
fn clbl_eval(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= clbl_par.y) { return; }
    let x = clbl_in[2u * i];
    let w = clbl_in[2u * i + 1u];
    var r: f32 = 0.0;
    switch (clbl_par.x) {
""" + cases + """
        default: { }
    }
    clbl_out[i] = r;
}
""")


def _hlsl_source() -> str:
    cases = "\n".join(f"        case {i}: r = {_call(name)}; break;" for i, name in enumerate(NAMES))
    return ("[[vk::binding(0, 0)]] StructuredBuffer<float> clbl_in;\n"
            "[[vk::binding(1, 0)]] RWStructuredBuffer<float> clbl_out;\n"
            "[[vk::binding(2, 0)]] cbuffer ClblPar { uint4 clbl_par; };\n"
            + library_source(NAMES, HLSLTarget()) + """
[numthreads(64, 1, 1)]
void clbl_eval(uint3 gid : SV_DispatchThreadID)
{
    uint i = gid.x;
    if (i >= clbl_par.y) return;
    float x = clbl_in[2 * i], w = clbl_in[2 * i + 1], r = 0.0;
    switch (clbl_par.x) {
""" + cases + """
        default: break;
    }
    clbl_out[i] = r;
}
""")


@pytest.mark.parametrize("link", [False, True], ids=["compile", "link"])
@pytest.mark.parametrize("version", list(HEADERS))
def test_glslang_accepts_the_glsl_library(tmp_path, version, link):
    exe = require_tool("glslangValidator", "glslang-tools", "it validates the GLSL export")
    path = tmp_path / f"lib_{version}.frag"
    path.write_text(_glsl_source(version))
    res = subprocess.run([exe] + (["-l"] if link else []) + [str(path)], capture_output=True,
                         text=True)
    assert res.returncode == 0, res.stdout + res.stderr


@pytest.fixture(scope="module")
def hlsl_spirv():
    from clbl.export.glslang import compile_hlsl

    require_tool("glslangValidator", "glslang-tools", "it compiles the HLSL export")
    return compile_hlsl(_hlsl_source(), "comp", "clbl_eval", "library.hlsl")


def test_hlsl_library_compiles_for_pixel_shaders(tmp_path):
    from clbl.export.glslang import compile_hlsl

    calls = " + ".join(_call(name).replace("(x", "(0.3").replace(", w)", ", 0.1)") for name in NAMES)
    text = library_source(NAMES, HLSLTarget()) + (
        f"\nfloat4 clbl_check() : SV_Target {{ return float4({calls}, 0.0, 0.0, 1.0); }}\n")
    assert compile_hlsl(text, "frag", "clbl_check", "library.ps.hlsl")[:4] == b"\x03\x02\x23\x07"


# ---- values ----------------------------------------------------------------------------

def _grid(p):
    xs = X_FRACT if p is not None and p.fn == "fract" else X
    xg, wg = np.meshgrid(xs, W_GRID)
    return xg.ravel().astype(np.float32), wg.ravel().astype(np.float32)


VERTEX = """#version 330 core
void main()
{
    vec2 p = vec2(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID >> 1) * 4 - 1));
    gl_Position = vec4(p, 0.0, 1.0);
}
"""
TEX_W = 1024


class GLEvaluator:
    """The GLSL library in one fragment shader (moderngl, EGL); ``(index, x, w)`` → float32."""

    def __init__(self):
        import moderngl

        try:
            self.ctx = moderngl.create_standalone_context(backend="egl")
        except Exception as exc:  # no EGL / GL 3.3
            pytest.fail(f"no headless EGL OpenGL context: {exc}")
        self.rows = 64
        self.prog = self.ctx.program(vertex_shader=VERTEX, fragment_shader=_glsl_source("330"))
        self.vao = self.ctx.vertex_array(self.prog, [])
        self.tex = self.ctx.texture((TEX_W, self.rows), 2, dtype="f4")
        self.tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.fbo = self.ctx.framebuffer(
            color_attachments=[self.ctx.texture((TEX_W, self.rows), 4, dtype="f4")])
        self.prog["samples"].value = 0
        self.device = self.ctx.info["GL_RENDERER"]

    def __call__(self, index, x, w):
        size = TEX_W * self.rows
        out = []
        for start in range(0, len(x), size):
            xs, ws = x[start: start + size], w[start: start + size]
            xw = np.zeros((size, 2), np.float32)
            xw[: len(xs), 0], xw[: len(xs), 1] = xs, ws
            self.tex.write(xw.tobytes())
            self.tex.use(0)
            self.prog["id"].value = index
            self.fbo.use()
            self.fbo.clear()
            self.vao.render(mode=self.ctx.TRIANGLES, vertices=3)
            got = np.frombuffer(self.fbo.read(components=4, dtype="f4"), np.float32)
            got = got.reshape(size, 4)[: len(xs)]
            assert np.array_equal(got[:, 1], xs) and np.array_equal(got[:, 2], ws), "lookup"
            out.append(got[:, 0])
        return np.concatenate(out)


class ComputeEvaluator:
    """The WGSL library, or the HLSL one as SPIR-V, as one wgpu compute shader (lavapipe)."""

    def __init__(self, code, label):
        from clbl.export import webgpu

        self.webgpu = webgpu
        self.module = webgpu.shader_module(code, label)
        self.device = webgpu.adapter_name()

    def __call__(self, index, x, w):
        data = np.stack([x, w], axis=1)
        return self.webgpu.run_compute(self.module, "clbl_eval", data, len(x), len(x),
                                       (index, len(x)))


@pytest.fixture(scope="module", params=["glsl", "wgsl", "hlsl"])
def evaluator(request, hlsl_spirv):
    if request.param == "glsl":
        return "glsl", GLEvaluator()
    if request.param == "wgsl":
        return "wgsl", ComputeEvaluator(_wgsl_source(), "library.wgsl")
    return "hlsl", ComputeEvaluator(hlsl_spirv, "library.spv")


@pytest.fixture(scope="module")
def errors(evaluator):
    """name → (max error, all finite, worst (x, w)) of the target against numpy."""
    target, ev = evaluator
    result = {"_target": f"{target} on {ev.device}"}
    for index, (name, p, n) in enumerate(CASES):
        if p is None:
            continue
        x, w = _grid(p)
        got = ev(index, x, w).astype(np.float64)
        ref = p.numpy(x.astype(np.float64), w.astype(np.float64), *([n] if n is not None else []))
        scale = np.maximum(1.0, np.abs(ref)) if p.relative else 1.0
        err = np.abs(got - ref) / scale
        i = int(np.argmax(err))
        result[name] = (float(err[i]), bool(np.all(np.isfinite(got))), (float(x[i]), float(w[i])))
    return result


def test_every_target_matches_numpy(errors):
    """Every primitive (pown at every exponent) within its tolerance, finite everywhere; the
    table prints with pytest -s."""
    lines = [f"{errors['_target']} vs numpy (exp, pown relative):"]
    bad = []
    for name, p, n in CASES:
        if p is None:
            continue
        err, finite, where = errors[name]
        lines.append(f"  {name:24s} {err:9.2e}  tol {p.tolerance:.0e}  worst (x, w) = {where}")
        if not finite or err > p.tolerance:
            bad.append((name, err, finite, where))
    print("\n".join(lines))
    assert not bad, bad


_erf, _erfc = np.vectorize(math.erf), np.vectorize(math.erfc)


def test_erf_erfc(evaluator):
    """The library's erf and erfc (the shading languages have none): <= 2e-7 absolute for every
    x; erfc keeps relative accuracy in its tail (x > 0 while erfc(x) is normal, x <= 9)."""
    target, ev = evaluator
    x = np.unique(np.concatenate([np.linspace(-12.0, 12.0, 48001), np.linspace(-1.0, 1.0, 8001),
                                  np.linspace(0.84, 0.85, 1001), -np.linspace(0.84, 0.85, 1001),
                                  [0.0, 1e-30, -1e-30, 1e-6, 30.0, -30.0, 1e6, -1e6]]))
    x = x.astype(np.float32)
    xd = x.astype(np.float64)
    erf = ev(NAMES.index("clbl_erf"), x, np.zeros_like(x)).astype(np.float64)
    erfc = ev(NAMES.index("clbl_erfc"), x, np.zeros_like(x)).astype(np.float64)
    e_erf, e_erfc = np.abs(erf - _erf(xd)), np.abs(erfc - _erfc(xd))
    tail = (xd > 0.0) & (xd <= 9.0)
    rel = e_erfc[tail] / _erfc(xd[tail])
    print(f"{target}: erf abs {e_erf.max():.2e}, erfc abs {e_erfc.max():.2e}, tail rel "
          f"{rel.max():.2e} at {xd[tail][rel.argmax()]:.6g}")
    assert np.all(np.isfinite(erf)) and np.all(np.isfinite(erfc))
    assert e_erf.max() <= 2e-7 and e_erfc.max() <= 2e-7
    assert rel.max() <= 2e-6


def test_cdf(evaluator):
    """Φ alone (clbl_cdf, what a Gaussian step takes): <= 3e-7 absolute for every z on every
    target, within [0, 1], and Φ(−z) = 1 − Φ(z) to rounding."""
    target, ev = evaluator
    z = np.unique(np.concatenate([np.linspace(-12.0, 12.0, 48001), np.linspace(-5.1, -4.9, 2001),
                                  [0.0, 1e-30, -1e-30, 30.0, -30.0, 1e6, -1e6]])).astype(np.float32)
    got = ev(NAMES.index("clbl_cdf"), z, np.zeros_like(z)).astype(np.float64)
    want = 0.5 * _erfc(-z.astype(np.float64) / math.sqrt(2.0))
    print(f"{target}: Φ abs {np.abs(got - want).max():.2e}")
    assert np.all(np.isfinite(got)) and got.min() >= 0.0 and got.max() <= 1.0
    assert np.abs(got - want).max() <= 3e-7
    mirrored = ev(NAMES.index("clbl_cdf"), -z, np.zeros_like(z)).astype(np.float64)
    assert np.abs(got + mirrored - 1.0).max() <= 2e-7


# ---- noise -----------------------------------------------------------------------------

NOISE = [("clbl_pnoise", 2)] + [(f"clbl_bl_pnoise_{k}", 4) for k in ("gauss", "box", "tent")] + [
    ("clbl_gabor", 4), ("clbl_bl_gabor", 6)]
NOISE_NAMES = [n for n, _ in NOISE]


def _noise_source(target: str) -> str:
    """One compute entry: function ``clbl_par.x`` of NOISE on six floats per point."""
    args = {n: ", ".join(f"a{j}" for j in range(k)) for n, k in NOISE}
    if target == "wgsl":
        cases = "\n".join(f"        case {i}u: {{ r = {n}({args[n]}); }}"
                          for i, n in enumerate(NOISE_NAMES))
        reads = "\n".join(f"    let a{j} = clbl_in[6u * i + {j}u];" for j in range(6))
        return (library_source(NOISE_NAMES, WGSLTarget()) + f"""
@group(0) @binding(0) var<storage, read> clbl_in: array<f32>;
@group(0) @binding(1) var<storage, read_write> clbl_out: array<f32>;
@group(0) @binding(2) var<uniform> clbl_par: vec4<u32>;
@compute @workgroup_size(64)
fn clbl_eval(@builtin(global_invocation_id) gid: vec3<u32>) {{
    let i = gid.x;
    if (i >= clbl_par.y) {{ return; }}
{reads}
    var r: f32 = 0.0;
    switch (clbl_par.x) {{
{cases}
        default: {{ }}
    }}
    clbl_out[i] = r;
}}
""")
    cases = "\n".join(f"        case {i}: r = {n}({args[n]}); break;" for i, n in enumerate(NOISE_NAMES))
    reads = "\n".join(f"    float a{j} = clbl_in[6 * i + {j}];" for j in range(6))
    return ("[[vk::binding(0, 0)]] StructuredBuffer<float> clbl_in;\n"
            "[[vk::binding(1, 0)]] RWStructuredBuffer<float> clbl_out;\n"
            "[[vk::binding(2, 0)]] cbuffer ClblPar { uint4 clbl_par; };\n"
            + library_source(NOISE_NAMES, HLSLTarget()) + f"""
[numthreads(64, 1, 1)]
void clbl_eval(uint3 gid : SV_DispatchThreadID)
{{
    uint i = gid.x;
    if (i >= clbl_par.y) return;
{reads}
    float r = 0.0;
    switch (clbl_par.x) {{
{cases}
        default: break;
    }}
    clbl_out[i] = r;
}}
""")


@pytest.mark.parametrize("target", ["wgsl", "hlsl"])
def test_noise_matches_numpy(target):
    """Perlin and Gabor noise and their band-limited forms, as the shading languages print them
    (a loop over Gabor's cells, the permutation packed four entries to a word), against the numpy
    references; GLSL's are tests/test_noise.py's GL renders."""
    from clbl import noise as Z
    from clbl.bandlimit import noise as BN
    from clbl.export import webgpu
    from clbl.export.glslang import compile_hlsl

    code = _noise_source(target)
    if target == "hlsl":
        code = compile_hlsl(code, "comp", "clbl_eval", "noise.hlsl")
    module = webgpu.shader_module(code, f"noise.{target}")
    rng = np.random.default_rng(7)
    n = 4096
    p = rng.uniform(-40.0, 40.0, (n, 2)).astype(np.float32)
    w = np.exp(rng.uniform(np.log(1e-3), np.log(1.5), (n, 2))).astype(np.float32)
    w[:64] = 0.0  # the unblurred limit
    f = rng.uniform(0.5, 4.0, n).astype(np.float32)
    om = rng.uniform(0.0, 3.2, n).astype(np.float32)
    refs = {"clbl_pnoise": (np.c_[p], Z.pnoise(p))}
    for k in ("gauss", "box", "tent"):
        refs[f"clbl_bl_pnoise_{k}"] = (np.c_[p, w], BN.pnoise_bl(p.astype(np.float64), w.astype(np.float64), k))
    refs["clbl_gabor"] = (np.c_[p, f, om], Z.gabor(p, f, om))
    refs["clbl_bl_gabor"] = (np.c_[p, w, f, om], BN.gabor_bl(p, w, f, om))
    for i, name in enumerate(NOISE_NAMES):
        args, ref = refs[name]
        data = np.zeros((n, 6), np.float32)
        data[:, : args.shape[1]] = args
        got = webgpu.run_compute(module, "clbl_eval", data, n, n, (i, n))
        err = np.abs(got - ref).max()
        print(f"{target} {name}: max |error| {err:.2e}")
        assert np.all(np.isfinite(got)) and err <= 1e-4, (name, err)
