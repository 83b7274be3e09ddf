"""The GLSL twins of the band-limited primitives: present, valid GLSL, and equal to numpy.

Every registered primitive must have its ``clbl_bl_<name>`` in ``bl_<fn>.glsl``; glslangValidator
must accept the whole library as ``#version 330 core`` and ``#version 300 es`` fragment shaders
(compiled and linked); and the functions rendered with moderngl (Mesa, EGL, headless) into an
RGBA32F framebuffer, one fragment per (x, w) sample, must match the numpy float64 references on
the x/w grids of tests/test_primitives.py.  glslangValidator (Debian glslang-tools, installed by
the Makefile) and an EGL OpenGL 3.3 context are required: these tests fail, never skip, when
either is missing.
"""

from __future__ import annotations

import math
import re
import subprocess

import numpy as np
import pytest

from clbl.bandlimit.glsl_primitives import GLSL_DIR, glsl_files, glsl_name, glsl_source
from clbl.bandlimit.primitives import FNS, PRIMITIVES
from clbl.testing.tools import require_tool

ALL = list(PRIMITIVES.values())
IDS = list(PRIMITIVES)

# the grids of tests/test_primitives.py (X, WIDTHS + SWITCHES, w = 0; fract out to |x| = 200)
from test_primitives import POWERS, SWITCHES, WIDTHS, X  # noqa: E402

X_FRACT = np.concatenate([X, np.linspace(-200, 200, 2001), np.arange(-200.0, 201.0, 0.5)])
W_GRID = np.array([0.0] + WIDTHS + SWITCHES)

HEADERS = {
    "330": "#version 330 core\n",
    "300es": "#version 300 es\nprecision highp float;\nprecision highp int;\n",
}
TEX_W = 1024  # samples per framebuffer row
ERF_ID = len(ALL)  # the shader's ids ERF_ID, ERF_ID + 1 evaluate clbl_erf, clbl_erfc


def _validator() -> str:
    return require_tool("glslangValidator", "glslang-tools", "it is required")


def _fragment_main() -> str:
    """main(): the primitive picked by uniform ``id`` at the sample texel under the fragment."""
    cases = "\n".join(
        f"        case {i}: r = {glsl_name(p)}({'x, w, n' if p.extra_int_arg else 'x, w'}); break;"
        for i, p in enumerate(ALL))
    cases += (f"\n        case {ERF_ID}: r = clbl_erf(x); break;"
              f"\n        case {ERF_ID + 1}: r = clbl_erfc(x); break;")
    return (
        "uniform sampler2D samples;\nuniform int id;\nuniform int n;\nout vec4 color;\n"
        "void main()\n{\n"
        "    vec2 xw = texelFetch(samples, ivec2(gl_FragCoord.xy), 0).xy;\n"
        "    float x = xw.x, w = xw.y, r = 0.0;\n"
        f"    switch (id) {{\n{cases}\n    }}\n"
        "    color = vec4(r, x, w, 1.0);\n}\n")


def _fragment_source(version: str) -> str:
    return HEADERS[version] + glsl_source(ALL) + "\n" + _fragment_main()


# ---- the library -------------------------------------------------------------------------

def test_api():
    assert GLSL_DIR.is_dir()
    assert glsl_name("fract_box") == "clbl_bl_fract_box" == glsl_name(PRIMITIVES["fract_box"])
    assert glsl_files(["fract_box", "abs_gauss", "fract_tent"]) == [
        "bl_common.glsl", "bl_fract.glsl", "bl_abs.glsl"]
    assert glsl_files([]) == ["bl_common.glsl"]
    assert glsl_files(ALL) == ["bl_common.glsl"] + [f"bl_{fn}.glsl" for fn in FNS]
    src = glsl_source(["sat_tent"])
    assert src.startswith((GLSL_DIR / "bl_common.glsl").read_text())
    assert "clbl_bl_sat_tent" in src and "clbl_bl_fract_box" not in src
    with pytest.raises(ValueError, match="fract_box"):
        glsl_name("frac_box")


@pytest.mark.parametrize("p", ALL, ids=IDS)
def test_every_primitive_has_a_glsl_function(p):
    name = glsl_name(p.name)
    assert name == p.cl_name
    text = (GLSL_DIR / f"bl_{p.fn}.glsl").read_text()
    args = r"float x,\s*float w,\s*int n" if p.extra_int_arg else r"float x,\s*float w"
    assert re.search(rf"^float {name}\({args}\)$", text, re.M), name


@pytest.mark.parametrize("fname", glsl_files(ALL))
def test_files_are_guarded_and_portable(fname):
    text = (GLSL_DIR / fname).read_text()
    guard = "CLBL_" + fname.upper().replace(".", "_")
    assert text.isascii()
    assert re.search(rf"^#ifndef {guard}\n#define {guard}\n", text, re.M), fname
    assert text.rstrip().endswith("#endif /* " + guard + " */")
    head = text.split("*/")[0]
    assert "mirrors" in head.lower() and fname.replace(".glsl", ".cl") in head
    code = re.sub(r"/\*.*?\*/|//[^\n]*", "", text, flags=re.S)
    assert not re.search(r"\d[fF]\b", code), "no f suffixes"
    assert "double" not in code and "#version" not in code


@pytest.mark.parametrize("link", [False, True], ids=["compile", "link"])
@pytest.mark.parametrize("version", list(HEADERS))
def test_glslang_accepts_the_library(tmp_path, version, link):
    exe = _validator()
    path = tmp_path / f"bl_{version}.frag"
    path.write_text(_fragment_source(version))
    cmd = [exe] + (["-l"] if link else []) + [str(path)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_each_file_needs_only_common(tmp_path):
    """bl_common.glsl + one bl_<fn>.glsl (included twice: the guards) is a valid ES shader."""
    exe = _validator()
    for fn in FNS:
        lib = glsl_source([f"{fn}_gauss"]) + "\n" + (GLSL_DIR / f"bl_{fn}.glsl").read_text()
        call = f"clbl_bl_{fn}_tent(0.3, 0.1{', 3' if fn == 'pown' else ''})"
        path = tmp_path / f"{fn}.frag"
        path.write_text(HEADERS["300es"] + lib + "\nout vec4 color;\n"
                        f"void main() {{ color = vec4({call}); }}\n")
        res = subprocess.run([exe, "-l", str(path)], capture_output=True, text=True)
        assert res.returncode == 0, (fn, res.stdout + res.stderr)


# ---- values, rendered with OpenGL ---------------------------------------------------------

VERTEX = """#version 330 core
void main()
{
    vec2 p = vec2(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID >> 1) * 4 - 1));
    gl_Position = vec4(p, 0.0, 1.0);
}
"""


def _extras(p):
    return list(POWERS) if p.extra_int_arg else [0]


def _grid(p):
    xg, wg = np.meshgrid(X_FRACT if p.fn == "fract" else X, W_GRID)
    return xg.ravel().astype(np.float32), wg.ravel().astype(np.float32)


class GLEvaluator:
    """One EGL context, one program holding every primitive; ``(p, x, w, n)`` → float32."""

    def __init__(self):
        try:
            import moderngl
        except ImportError as exc:
            pytest.fail(f"moderngl is required for the GLSL tests: {exc}")
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl")
        except Exception as exc:  # no EGL / GL 3.3
            pytest.fail(f"no headless EGL OpenGL context: {exc}")
        self.rows = max([64] + [-(-len(_grid(p)[0]) // TEX_W) for p in ALL])
        self.prog = self.ctx.program(vertex_shader=VERTEX, fragment_shader=_fragment_source("330"))
        self.vao = self.ctx.vertex_array(self.prog, [])
        self.tex = self.ctx.texture((TEX_W, self.rows), 2, dtype="f4")
        self.tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.fbo = self.ctx.framebuffer(
            color_attachments=[self.ctx.texture((TEX_W, self.rows), 4, dtype="f4")])
        self.prog["samples"].value = 0
        self.renderer = self.ctx.info["GL_RENDERER"]

    def __call__(self, p, x, w, n=0):
        """``p`` a Primitive, or ERF_ID / ERF_ID + 1 for clbl_erf / clbl_erfc."""
        size = TEX_W * self.rows
        xw = np.zeros((size, 2), np.float32)
        xw[: len(x), 0], xw[: len(x), 1] = x, w
        self.tex.write(xw.tobytes())
        self.tex.use(0)
        self.prog["id"].value = p if isinstance(p, int) else IDS.index(p.name)
        self.prog["n"].value = int(n)
        self.fbo.use()
        self.fbo.clear()
        self.vao.render(mode=self.ctx.TRIANGLES, vertices=3)
        out = np.frombuffer(self.fbo.read(components=4, dtype="f4"), np.float32).reshape(size, 4)
        out = out[: len(x)]
        assert np.array_equal(out[:, 1], x) and np.array_equal(out[:, 2], w), "sample lookup"
        return out[:, 0]


@pytest.fixture(scope="module")
def gl():
    return GLEvaluator()


@pytest.fixture(scope="module")
def gl_errors(gl):
    """name → (max error, all finite, worst (x, w, n)) of the GL render against numpy."""
    errors = {}
    for p in ALL:
        x, w = _grid(p)
        worst = (-1.0, True, None)
        for n in _extras(p):
            got = gl(p, x, w, n).astype(np.float64)
            extra = (n,) if p.extra_int_arg else ()
            ref = p.numpy(x.astype(np.float64), w.astype(np.float64), *extra)
            scale = np.maximum(1.0, np.abs(ref)) if p.relative else 1.0
            err = np.abs(got - ref) / scale
            i = int(np.argmax(err))
            finite = bool(np.all(np.isfinite(got)))
            if err[i] > worst[0] or not finite:
                worst = (float(err[i]), finite and worst[1], (float(x[i]), float(w[i]), n))
        errors[p.name] = worst
    errors["_renderer"] = gl.renderer
    return errors


@pytest.mark.parametrize("p", ALL, ids=IDS)
def test_glsl_matches_numpy(gl_errors, p):
    err, finite, where = gl_errors[p.name]
    assert finite and err <= p.tolerance, (p.name, err, "at (x, w, n) =", where)


def test_report_glsl_errors(gl_errors):
    """Prints the max error per primitive (pytest -s or -rP shows it)."""
    lines = [f"GLSL vs numpy on {gl_errors['_renderer']} (exp, pown relative):"]
    for p in ALL:
        err, _, where = gl_errors[p.name]
        lines.append(f"  {p.name:13s} {err:9.2e}  tol {p.tolerance:.0e}  worst (x, w, n) = {where}")
    print("\n".join(lines))
    assert all(gl_errors[p.name][0] <= p.tolerance for p in ALL)


_erf, _erfc = np.vectorize(math.erf), np.vectorize(math.erfc)


def test_glsl_erf_erfc(gl):
    """clbl_erf, clbl_erfc: <= 2e-7 absolute for every x; erfc keeps relative accuracy in its
    tail (x > 0 while erfc(x) is a normal float32, x <= 9)."""
    x = np.unique(np.concatenate([np.linspace(-12.0, 12.0, 48001), np.linspace(-1.0, 1.0, 8001),
                                  np.linspace(0.84, 0.85, 1001), -np.linspace(0.84, 0.85, 1001),
                                  [0.0, 1e-30, -1e-30, 1e-6, 30.0, -30.0, 1e6, -1e6]]))
    x = x.astype(np.float32)
    assert len(x) <= TEX_W * gl.rows
    xd = x.astype(np.float64)
    erf = gl(ERF_ID, x, np.zeros_like(x)).astype(np.float64)
    erfc = gl(ERF_ID + 1, x, np.zeros_like(x)).astype(np.float64)
    e_erf, e_erfc = np.abs(erf - _erf(xd)), np.abs(erfc - _erfc(xd))
    tail = (xd > 0.0) & (xd <= 9.0)
    rel = e_erfc[tail] / _erfc(xd[tail])
    print(f"clbl_erf abs {e_erf.max():.2e} at {xd[e_erf.argmax()]:.6g}; clbl_erfc abs "
          f"{e_erfc.max():.2e} at {xd[e_erfc.argmax()]:.6g}, tail rel {rel.max():.2e} at "
          f"{xd[tail][rel.argmax()]:.6g}")
    assert np.all(np.isfinite(erf)) and np.all(np.isfinite(erfc))
    assert e_erf.max() <= 2e-7 and e_erfc.max() <= 2e-7
    assert rel.max() <= 2e-6
