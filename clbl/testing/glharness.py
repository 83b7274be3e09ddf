"""Each convention's environment on Mesa GL, to hold clbl's reading of a shader to what GL
makes of the same source: the file as found, wrapped the way its environment runs it
(Shadertoy's uniforms and a ``main`` calling ``mainImage``; a GLSL fragment shader as it is;
three.js's GLSL 3 prefix; Godot's built-ins), preprocessed by glslang (``-E``: its #includes
and -D macros) and compiled and drawn by Mesa on a canvas of ``width`` x ``height`` pixels,
with every uniform at the value clbl gave it, and every float at 32 bits (as desktop GPUs,
where Mesa's GLSL ES would compute mediump in 16).  :func:`clbl_pixels` is clbl's render of the same
pixels at one sample each (uv = pixel centre / canvas).
"""

from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from clbl.lang import conventions as C
from clbl.bandlimit.screen import SIGMA_PX
from clbl.scene.inputs import DEFAULT_TIME
from clbl.source.preprocess import standard_includes



def _vertex(version: str, varying: str = "clbl_uv") -> str:
    """A full-screen vertex shader of ``version`` (Mesa links only equal versions), passing
    the canvas coordinate in [0, 1] (at pixel centres: the pixel's centre over the canvas)."""
    old = version.split()[0] in ("100", "110", "120")
    inp, out = ("attribute", "varying") if old else ("in", "out")
    return (f"#version {version}\n{inp} vec2 in_pos;\n{out} vec2 {varying};\nvoid main() {{ "
            f"{varying} = in_pos * 0.5 + 0.5; gl_Position = vec4(in_pos, 0.0, 1.0); }}\n")


class GLHarnessError(RuntimeError):
    """glslang or Mesa refused the wrapped source (the message has their errors)."""


def _version(text: str) -> tuple[str | None, str]:
    """The #version line's words and the text without that line."""
    m = re.match(r"(\s*(?://[^\n]*\n|/\*.*?\*/\s*)*)#version\s+([^\n]*)\n", text, re.S)
    if m is None:
        return None, text
    return m[2].strip(), text[:m.start(2) - len("#version ")] + text[m.end():]


def _godot_glsl(text: str) -> str:
    """Godot's language as GLSL: its header statements out, the hints off its uniforms."""
    text = re.sub(r"^\s*(shader_type|render_mode|group_uniforms)\b[^;]*;", "", text, flags=re.M)
    return re.sub(r"(uniform\s+\w+\s+\w+)\s*:[^=;]*", r"\1", text)


def environment(shader, text: str) -> tuple[str, str, str]:
    """(fragment source, its version for the vertex shader, the colour expression) that runs
    the author's ``text`` as ``shader``'s convention does."""
    source = shader.source
    conv = source.choice.convention
    version, body = _version(text)
    uniforms = [g for g in shader.checked.uniforms if g.provided]
    if conv is C.SHADERTOY:
        decls = "\n".join(f"uniform {g.ty} {g.name};" for g in uniforms)
        return ("#version 300 es\nprecision highp float;\nprecision highp int;\n" + decls
                + "\nout vec4 clbl_out;\n#line 1\n" + body
                + "\nvoid main() { mainImage(clbl_out, gl_FragCoord.xy); }\n", "300 es",
                "clbl_out")
    if conv in (C.GLSL, C.THREEJS):  # Shadertoy's uniforms, where its player declares them
        body = C.with_declarations(body, C.implicit_uniforms(source.choice, source.program))
    if conv is C.GLSL:
        version = version or "100"
        # a GLSL ES fragment shader has no default float precision: the players that run a
        # source without one (Shadertoy's before mainImage, GLSL Sandbox) give it highp
        default = "precision highp float;\n" if version.endswith(("es", "100")) else ""
        return f"#version {version}\n{default}" + body, version, ""
    if conv is C.THREEJS:  # three.js's WebGLProgram prefix for a GLSL 3 ShaderMaterial
        return ("#version 300 es\nprecision highp float;\nprecision highp int;\n"
                "#define varying in\nlayout(location = 0) out highp vec4 pc_fragColor;\n"
                "#define gl_FragColor pc_fragColor\n#line 1\n" + body, "300 es", "")
    if conv is C.GODOT:  # a stand-in for Godot's runtime: its built-ins from GL's
        kind = C.godot_kind(source.program)
        provided = C.provides(source.choice, source.program)
        decls = "\n".join(p.declaration().replace("in ", "", 1) if p.storage == "in"
                          else p.declaration() for p in provided)
        setup = ["UV = clbl_uv;", "SCREEN_UV = clbl_uv;", "FRAGCOORD = gl_FragCoord;",
                 "NORMAL = vec3(0.0, 0.0, 1.0);"]
        if kind == "canvas_item":
            setup += ["COLOR = vec4(1.0);", "SCREEN_PIXEL_SIZE = 1.0 / clbl_canvas;",
                      "TEXTURE_PIXEL_SIZE = 1.0 / clbl_canvas;", "POINT_COORD = clbl_uv;"]
            out = "COLOR"
        else:
            setup += ["UV2 = clbl_uv;", "ALBEDO = vec3(1.0);", "ALPHA = 1.0;", "FRONT_FACING = true;",
                      "VIEW = vec3(0.0, 0.0, 1.0);", "VERTEX = vec3(0.0);"]
            out = "vec4(ALBEDO, ALPHA)"
        return ("#version 450 core\n" + decls + "\nin vec2 clbl_uv;\nuniform vec2 clbl_canvas;\n"
                "out vec4 clbl_out;\n#line 1\n" + _godot_glsl(body)
                + f"\nvoid main() {{ {' '.join(setup)} fragment(); clbl_out = {out}; }}\n",
                "450 core", "")
    if conv is C.FUNCTION:  # the calling convention is clbl's own wrapper, run by GL
        wrapper = C.wrapper_source(source.choice, source.program, source.options)
        colour = C.vec4_of("clbl_main(clbl_uv)", C.colour_type(source.choice, source.program))
        return ("#version 450 core\n" + body + "\n" + wrapper + "in vec2 clbl_uv;\n"
                f"out vec4 clbl_out;\nvoid main() {{ clbl_out = {colour}; }}\n", "450 core", "")
    raise GLHarnessError(f"no GL environment for the {conv.name} convention")


def _varying(shader) -> str:
    """The name the fragment shader reads the canvas coordinate by (three.js's vUv)."""
    conv = shader.source.choice.convention
    if conv in (C.GLSL, C.THREEJS):
        uv = C.uv_varying(shader.source.program)
        if uv is not None:
            return uv.decl.name
    return "clbl_uv"


def preprocess_with_glslang(text: str, defines=(), include_dirs=(), directory=None) -> str:
    """glslangValidator -E of a fragment shader: its macros and includes expanded (the #line
    and include-extension lines it adds, which Mesa does not take, removed)."""
    version, body = _version(standard_includes(text))
    head = f"#version {version}\n" if version else ""
    if "#include" in body:
        head += "#extension GL_GOOGLE_include_directive : enable\n"
    with tempfile.TemporaryDirectory() as tmp:  # (never in the shader's folder: the tree)
        path = Path(tmp) / "shader.frag"
        path.write_text(head + body)
        args = ["glslangValidator", "-E", "-S", "frag"]
        args += [f"-D{n}={v}" for n, v in dict(defines).items()]
        # the shader's own folder first, as its quoted includes are searched next to it
        args += [f"-I{d}" for d in ([directory] if directory else []) + list(include_dirs)]
        proc = subprocess.run(args + [str(path)], capture_output=True, text=True, timeout=60)
    if proc.returncode != 0:
        raise GLHarnessError(f"glslangValidator -E failed:\n{proc.stdout}{proc.stderr}")
    lines = [l for l in proc.stdout.splitlines()
             if not re.match(r"\s*#\s*(line|extension\s+GL_GOOGLE_)", l)]
    return "\n".join(lines) + "\n"


def uniform_values(shader, width: int, height: int, time: float) -> dict[str, tuple]:
    """Every uniform's value as clbl reads it (time: ``time``; the canvas: width x height)."""
    out = {}
    for name, u in shader.source.uniforms.items():
        out[name] = (time,) if u.value is None else u.value
    return out


def gl_pixels(shader, text: str, width: int, height: int, time: float = DEFAULT_TIME,
              ctx=None, directory=None) -> np.ndarray:
    """The author's ``text`` drawn by Mesa GL as ``shader``'s convention runs it: (height,
    width, channels), row 0 at the bottom (gl_FragCoord's y)."""
    opts = shader.source.options
    fragment, vertex_version, _ = environment(shader, text)
    fragment = preprocess_with_glslang(fragment, opts.defines, opts.include_dirs, directory)
    # as a desktop GPU runs it: Mesa computes GLSL ES's mediump in 16 bits, clbl (and most
    # GPUs but phones') in 32
    fragment = re.sub(r"\b(mediump|lowp)\b", "highp", fragment)
    image = draw(fragment, vertex_version, _varying(shader),
                 uniform_values(shader, width, height, time), width, height, ctx)
    return image[..., :3] if shader.channels == 3 else image[..., :1]


def draw(fragment: str, version: str, varying: str, uniforms: dict, width: int, height: int,
         ctx=None) -> np.ndarray:
    """A fragment shader of ``version`` drawn over the canvas by Mesa: (height, width, 4), row 0
    at the bottom; ``varying`` is the canvas coordinate in [0, 1] it may read."""
    import moderngl

    # (moderngl's stubs type backend as a dict; its documented value is the string)
    ctx = ctx or moderngl.create_standalone_context(backend="egl")  # type: ignore[arg-type]
    try:
        prog = ctx.program(vertex_shader=_vertex(version, varying), fragment_shader=fragment)
    except moderngl.Error as exc:
        raise GLHarnessError(f"Mesa refused the shader:\n{exc}") from None
    for name, value in uniforms.items():
        if name in prog:
            member = prog[name]
            member.value = value[0] if len(value) == 1 else tuple(value)
    if "clbl_canvas" in prog:
        prog["clbl_canvas"].value = (float(width), float(height))
    tri = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
    vao = ctx.vertex_array(prog, [(tri, "2f", "in_pos")])
    fbo = ctx.framebuffer(color_attachments=[ctx.texture((width, height), 4, dtype="f4")])
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 1.0)
    vao.render(moderngl.TRIANGLES)
    data = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(height, width, 4)
    for obj in (fbo, vao, tri, prog):
        obj.release()
    return data


def canvas_uv(shader, s, t) -> np.ndarray:
    """clbl's texture coordinate at canvas coordinates (s, t) in [0, 1]: times the span the
    canvas covers, for the conventions that have one."""
    span = shader.source.options.span if C.uses_canvas(shader.source.choice.convention) else 1.0
    return (np.stack([s, t], -1) * span).astype(np.float32)


def canvas_footprint(shader, width: int, height: int, n: int) -> np.ndarray:
    """The footprint input (σ_s, σ_t) of the canvas's pixels: the pixel filter's half a pixel
    in texture units (what dFdx and dFdy read)."""
    step = canvas_uv(shader, np.array([1.0 / width]), np.array([1.0 / height]))[0]
    return np.broadcast_to(np.float32(SIGMA_PX) * step, (n, 2)).astype(np.float32)


def clbl_pixels(shader, width: int, height: int, time: float = DEFAULT_TIME,
                program=None) -> np.ndarray:
    """clbl's one-sample render of the same pixels: uv at each pixel's centre over the
    canvas, (height, width, channels), row 0 at the bottom."""
    from clbl.render import ShaderProgram

    ys, xs = np.mgrid[0:height, 0:width] + 0.5
    n = width * height
    inputs = {"uv": canvas_uv(shader, xs.ravel() / width, ys.ravel() / height),
              "time": np.full(n, time, np.float32),
              "sigma": canvas_footprint(shader, width, height, n),
              "sigma_st": np.zeros(n, np.float32)}  # (s along x, t along y: no cross term)
    program = program or ShaderProgram(shader.root)
    out = np.asarray(program.evaluate(inputs), np.float32)
    return out.reshape(height, width, -1) if out.ndim > 1 else out.reshape(height, width, 1)


def _off(a, b) -> np.ndarray:
    return np.where(np.isnan(a) & np.isnan(b), 0.0, np.abs(a - b)) > 1e-3


def assert_agrees(got, want, twin, what: str):
    """``got`` (clbl's OpenCL) within 1e-3 of ``want`` (GL) but where float32 rounding alone
    tells two correct evaluations apart: a hash such as fract(sin(x)·43758) makes one ulp of
    sin a difference of 3e-3.  ``twin`` (clbl's numpy evaluation of the same program) measures
    that floor: GL may differ from clbl on no more values than clbl's two evaluators differ on
    (three times, and 0.5% for edges through a pixel's centre, which fall either way)."""
    off, floor = np.mean(_off(got, want)), np.mean(_off(got, twin))
    assert off <= 3 * floor + 0.005, (
        f"{what}: {off:.1%} of the values off by more than 1e-3 (between clbl's own two "
        f"float32 evaluations: {floor:.1%})")


__all__ = ["GLHarnessError", "assert_agrees", "clbl_pixels", "draw", "environment", "gl_pixels"]
