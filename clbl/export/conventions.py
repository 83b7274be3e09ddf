"""The band-limited shader written back in the convention its source came in
(clbl.lang.conventions): a Shadertoy Image tab, a GLSL fragment shader with the author's
uniforms and output, a three.js ShaderMaterial fragment shader, a Godot ``.gdshader`` with its
uniforms and hints, or a library function with the author's parameters.

Each form computes clbl's texture coordinate the way the convention's wrapper fed it (pixel
coordinates over the canvas, or the author's ``vUv``/``UV``), the footprint ``sigma`` from its
screen-space derivatives (docs/primitives.md), and calls ``shade_bl`` with the author's own
uniforms.  :func:`validation_source` turns each into the GLSL its environment would compile, for
glslangValidator (clbl.export.validate).
"""

from __future__ import annotations

import re

import numpy as np

from clbl.codegen.glsl import GLSLTarget, entry_params, inputs_of, library
from clbl.ir import nodes as N
from clbl.ir.mapper import uniforms_of
from clbl.lang import ast
from clbl.lang import conventions as C
from clbl.lang.loops import const_scalar
from clbl.lang import types as T
from clbl.source import Version

SIGMA_PX = 0.5
#: the file each convention's form is written to
FILES = {"shadertoy": "image_bl.glsl", "glsl": "shade_bl.frag", "threejs": "shade_bl.threejs.frag",
         "godot": "shade_bl.gdshader"}
_TARGET = GLSLTarget()


def file_name(source) -> str | None:
    conv = source.convention
    if conv == "function":
        return f"{source.choice.author_entry}_bl.glsl"
    return FILES.get(conv)


def convention_files(root: N.Expr, source, header: str = "") -> dict[str, str]:
    """File name → text of ``root`` in ``source``'s convention (none for clbl's own, whose
    forms are clbl.export.forms')."""
    name = file_name(source)
    if name is None:
        return {}
    writer = {"shadertoy": _shadertoy, "glsl": _glsl, "threejs": _threejs, "godot": _godot,
              "function": _function}[source.convention]
    head = "".join(f"// {line}\n" for line in header.splitlines())
    text = writer(root, source)
    if text.startswith("#version"):  # nothing but the version before it
        version, _, rest = text.partition("\n")
        return {name: f"{version}\n{head}{rest}"}
    return {name: head + text}


# ---------------------------------------------------------------- pieces

def _value(ty: str, value: tuple) -> str:
    kind = "float" if T.is_float(ty) else ty
    parts = [_TARGET.literal_text(v, kind) for v in value]
    return parts[0] if len(parts) == 1 else f"{ty}({', '.join(parts)})"


#: the footprint from the texture coordinate's screen derivatives clbl_dx = (∂s/∂x, ∂t/∂x) and
#: clbl_dy: (σ_s, σ_t) and the covariance's cross term Σ_st = σ_px² (∂s/∂x ∂t/∂x + ∂s/∂y ∂t/∂y)
#: (clbl.scene.camera.footprint_cross), in the C-family languages' common syntax
FOOTPRINT_FROM_DERIVATIVES = (
    "CLBL_SIGMA_PX * sqrt(clbl_dx * clbl_dx + clbl_dy * clbl_dy)",
    "CLBL_SIGMA_PX * CLBL_SIGMA_PX * (clbl_dx.x * clbl_dx.y + clbl_dy.x * clbl_dy.y)")


def footprint_statements(uv: str, target=_TARGET) -> list[str]:
    """The statements of ``target``'s language that compute the footprint ``sigma`` and
    ``sigma_st`` from the screen derivatives of the varying ``uv``."""
    dx, dy = target.derivatives
    sigma, cross = FOOTPRINT_FROM_DERIVATIVES
    return [target.local("clbl_dx", "vec2", f"{dx}({uv})"),
            target.local("clbl_dy", "vec2", f"{dy}({uv})"),
            target.local("sigma", "vec2", sigma), target.local("sigma_st", "float", cross)]


def _constants(source, canvas: bool = True) -> list[str]:
    w, h = (f"{float(c)!r}" for c in source.options.canvas)
    lines = [f"const float CLBL_SIGMA_PX = {SIGMA_PX!r};  // std. dev. of the pixel filter, px",
             f"const float CLBL_SPAN = {float(source.options.span)!r};  // texture units a "
             "canvas covers in clbl's scene"]
    if canvas:
        lines.append(f"const vec2 CLBL_CANVAS = vec2({w}, {h});  // clbl's canvas: pixel "
                     "coordinates are uv / CLBL_SPAN * CLBL_CANVAS")
    return lines


def _time_name(source) -> str | None:
    return next((u.name for u in source.uniforms.values() if u.input == "time"), None)


def _call(root: N.Expr, source, uv: str, names: dict[str, str] | None = None) -> str:
    """``shade_bl(uv, sigma, ...)`` with the convention's names for its inputs."""
    names = {"time": _time_name(source) or "time"} | (names or {})
    args = [uv, "sigma"] + [names.get(n, n) for n, _ in entry_params(root)[2:]]
    return f"shade_bl({', '.join(args)})"


def _colour(root: N.Expr, source, call: str, ty: str = "vec4") -> str:
    """The author's colour type from shade_bl's channels (and a constant alpha)."""
    rgb = f"vec3({call})" if T.size(root.ty) == 1 else call
    if ty == "float":
        return call if T.size(root.ty) == 1 else f"{call}.r"
    if ty == "vec3":
        return rgb
    alpha = source.alpha
    return f"vec4({rgb}, {_TARGET.literal_text(1.0 if alpha is None else alpha, 'float')})"


def _alpha_note(source) -> list[str]:
    if source.alpha is not None:
        return []
    return ["// note: the original's alpha varies; clbl band-limits colour only, and writes 1.0"]


def _author_uniforms(source) -> list[ast.GlobalVar]:
    return [g for g in source.program.globals if g.storage == "uniform"]


def _uniform_line(g: ast.GlobalVar, source, initializer: bool, hints: bool = False) -> str:
    ty, name = g.decl.type_name, g.decl.name
    value = source.uniforms.get(name)
    hint = ""
    if hints and g.hints:
        hint = " : " + ", ".join(_hint(h) for h in g.hints)
    if value is None or value.value is None or T.is_sampler(ty):
        return f"uniform {ty} {name}{hint};"
    shown = _value(ty, value.value)
    if initializer:
        return f"uniform {ty} {name}{hint} = {shown};"
    return f"uniform {ty} {name};  // clbl rendered it at {shown}"


def _hint(h: ast.Hint) -> str:
    if not h.args:
        return h.name
    args = []
    for a in h.args:
        v = const_scalar(a, lambda n: None)
        args.append(_TARGET.literal_text(float(v), "float") if isinstance(v, np.floating)
                    else str(int(v)))
    return f"{h.name}({', '.join(args)})"


def _main(body: list[str], signature: str = "void main()") -> list[str]:
    return [signature, "{"] + [f"    {line}" for line in body] + ["}"]


# ---------------------------------------------------------------- the forms

def _shadertoy(root: N.Expr, source) -> str:
    """The Image tab: Shadertoy's own uniforms stay its own; any other is a constant of its
    value (a Shadertoy shader declares no uniforms)."""
    own = set(C.SHADERTOY.roles)
    consts = [f"const {u.ty} {u.name} = {_value(u.ty, u.value)};"
              for u in uniforms_of(root) if u.name not in own]
    body = ["vec2 uv = fragCoord / CLBL_CANVAS * CLBL_SPAN;", *footprint_statements("uv"),
            f"fragColor = {_colour(root, source, _call(root, source, 'uv', {'time': 'iTime'}))};"]
    lines = (_constants(source) + consts + _alpha_note(source) + ["", library(root)]
             + _main(body, "void mainImage(out vec4 fragColor, in vec2 fragCoord)"))
    return "\n".join(lines) + "\n"


def _glsl_inputs(source, varying: str) -> tuple[list[str], str]:
    """The declaration of the author's texture-coordinate input, and uv's expression."""
    uv_input = C.uv_varying(source.program)
    if uv_input is None:
        return [], "gl_FragCoord.xy / CLBL_CANVAS * CLBL_SPAN"
    return [f"{varying} vec2 {uv_input.decl.name};"], f"{uv_input.decl.name} * CLBL_SPAN"


def export_version(version) -> Version:
    """The version a GLSL form is written in: the author's, or for GLSL before 1.30 and GLSL
    ES 1.00 (no #version: WebGL 1) the first with the integer operations the band-limited
    primitives use, GLSL ES 3.00 (WebGL 2) or GLSL 3.30."""
    if version.number >= 130 and version.number != 100:
        return version
    return Version(300, "es", True) if version.es else Version(330, "core", True)


def _glsl(root: N.Expr, source) -> str:
    """A fragment shader as the author's: their #version (GLSL ES 1.00 made 3.00) and
    precision, their uniforms (at clbl's values where the version allows an initializer), their
    output variable (gl_FragColor made an ``out vec4 fragColor`` where it must)."""
    version = export_version(source.version)
    upgraded = version is not source.version
    lines = [version.line] if version.explicit else []
    if upgraded:
        lines.append(f"// (the source is {source.version.line[1:] if source.version.explicit else 'GLSL ES 1.00'}: "
                     "the band-limited primitives need the integer operations of this version)")
    precisions = [h.words for h in source.program.headers("precision")]
    if version.es and not any(w[1] == "float" for w in precisions):
        precisions.append(("highp", "float"))  # GLSL ES has no default float precision
    lines += [f"precision {' '.join(w)};" for w in precisions]
    lines += [_uniform_line(g, source, initializer=not version.es) for g in
              _author_uniforms(source)]
    inputs, uv = _glsl_inputs(source, "in")
    out = C.output_variable(source.program)
    if out is None and upgraded:  # gl_FragColor is GLSL ES 1.00's and GLSL 1.20's
        lines += inputs + ["out vec4 fragColor;"]
        target, ty = "fragColor", "vec4"
    else:
        lines += inputs + ([f"out {out.decl.type_name} {out.decl.name};"] if out else [])
        target, ty = (out.decl.name, out.decl.type_name) if out else ("gl_FragColor", "vec4")
    body = [f"vec2 uv = {uv};", *footprint_statements("uv"),
            f"{target} = {_colour(root, source, _call(root, source, 'uv'), ty)};"]
    lines += _constants(source) + _alpha_note(source) + ["", library(root)] + _main(body)
    return "\n".join(lines) + "\n"


def _threejs(root: N.Expr, source) -> str:
    """A ShaderMaterial's fragmentShader: three.js adds #version, precision and gl_FragColor's
    output; the uniforms are the material's (its ``uniforms`` object sets them)."""
    lines = [_uniform_line(g, source, initializer=False) for g in _author_uniforms(source)]
    inputs, uv = _glsl_inputs(source, "varying")
    body = [f"vec2 uv = {uv};", *footprint_statements("uv"),
            f"gl_FragColor = {_colour(root, source, _call(root, source, 'uv'))};"]
    lines += inputs + _constants(source) + _alpha_note(source) + ["", library(root)] + _main(body)
    return "\n".join(lines) + "\n"


def _godot(root: N.Expr, source) -> str:
    """A .gdshader: the author's shader_type, render_mode and uniforms with their hints."""
    program = source.program
    kind = C.godot_kind(program)
    lines = [f"shader_type {kind};"]
    lines += [f"render_mode {', '.join(h.words)};" for h in program.headers("render_mode")]
    lines += [_uniform_line(g, source, initializer=True, hints=True)
              for g in _author_uniforms(source)]
    call = _call(root, source, "uv", {"time": "TIME"})
    if kind == "canvas_item":
        out = [f"COLOR = {_colour(root, source, call)};"]
    else:
        alpha = source.alpha
        out = [f"ALBEDO = {_colour(root, source, call, 'vec3')};"]
        if alpha is not None and alpha != 1.0:
            out.append(f"ALPHA = {_TARGET.literal_text(alpha, 'float')};")
    body = ["vec2 uv = UV * CLBL_SPAN;", *footprint_statements("uv"), *out]
    lines += _constants(source, canvas=False) + _alpha_note(source) + ["", library(root)]
    return "\n".join(lines + _main(body, "void fragment()")) + "\n"


def _function(root: N.Expr, source) -> str:
    """``NAME_bl``: the author's function of (coordinate, sigma, its other inputs), returning
    the colour it computed.  A vec3 coordinate is read as (uv, 0): clbl's surfaces are 2-D."""
    fn = source.program.entry_function(source.choice.author_entry)
    coord = C.coordinate(fn)
    # (read by gradient widths and by the cross term of products)
    cross = ["float sigma_st"] if "sigma_st" in inputs_of(root) else []
    params = [f"{coord.type_name} {coord.name}", "vec2 sigma", *cross] + [
        f"{p.type_name} {p.name}" for p in fn.params if p is not coord and not p.writes]
    ty = source.choice.convention and C.colour_type(source.choice, source.program)
    uv = coord.name if coord.type_name == "vec2" else f"{coord.name}.xy"
    body = [f"return {_colour(root, source, _call(root, source, uv), ty)};"]
    lines = _alpha_note(source) + ["", library(root)]
    return "\n".join(lines + _main(body, f"{ty} {fn.name}_bl({', '.join(params)})")) + "\n"


# ---------------------------------------------------------------- validation

def validation_source(name: str, text: str, source) -> str:
    """The GLSL the convention's environment compiles of form ``name``, whole (a #version and
    a main), for glslangValidator."""
    conv = source.convention
    if conv == "shadertoy":
        decls = "\n".join(p.declaration() for p in C.SHADERTOY.provides)
        return ("#version 300 es\nprecision highp float;\nprecision highp int;\n" + decls
                + "\nout vec4 clbl_out;\n" + text
                + "\nvoid main() { mainImage(clbl_out, gl_FragCoord.xy); }\n")
    if conv in ("glsl", "threejs"):  # Shadertoy's uniforms, where the player declares them
        text = C.with_declarations(text, C.implicit_uniforms(source.choice, source.program))
    if conv == "glsl":
        return text if text.startswith("#version") else "#version 100\n" + text
    if conv == "threejs":  # as three.js's WebGLProgram prefixes a GLSL 3 ShaderMaterial
        return ("#version 300 es\nprecision highp float;\nprecision highp int;\n"
                "#define varying in\nlayout(location = 0) out highp vec4 pc_fragColor;\n"
                "#define gl_FragColor pc_fragColor\n" + text)
    if conv == "godot":
        return _godot_as_glsl(text, source)
    return ("#version 330 core\nout vec4 clbl_out;\n" + text
            + "\nvoid main() { clbl_out = vec4(0.0); }\n")


def _godot_as_glsl(text: str, source) -> str:
    """A .gdshader as GLSL: its header out, its hints off its uniforms, Godot's built-ins
    declared (clbl.lang.conventions) and a main that runs fragment()."""
    kind = C.godot_kind(source.program)
    provided = C.provides(C.Choice(C.GODOT, "fragment"), source.program)
    body = []
    for line in text.splitlines():
        if re.match(r"\s*(shader_type|render_mode)\b", line):
            continue
        if line.startswith("uniform "):
            line = re.sub(r"\s*:[^=;]*(?=[=;])", "", line, count=1)
        body.append(line)
    decls = [p.declaration().replace("in ", "", 1) if p.storage == "in" else p.declaration()
             for p in provided]
    out = "COLOR" if kind == "canvas_item" else "vec4(ALBEDO, ALPHA)"
    return ("#version 450 core\n" + "\n".join(decls) + "\nout vec4 clbl_out;\n"
            + "\n".join(body) + f"\nvoid main() {{ fragment(); clbl_out = {out}; }}\n")
