"""Shader conventions: the entry, inputs and output an author's environment gives a fragment
shader, mapped onto clbl's scene (docs/conventions.md).

=========  ===========================================  ==================================
name       the entry it recognizes                      what it provides
=========  ===========================================  ==================================
clbl       ``float|vec3 shade(vec2 uv, ...)``           scene inputs as parameters
shadertoy  ``void mainImage(out vec4, in vec2)``        ``iResolution``, ``iTime``, ``iMouse``..
glsl       ``void main()``                              ``gl_FragCoord``, ``gl_FragColor``
threejs    ``void main()`` with ``varying vec2 vUv``    as glsl (three.js ShaderMaterial)
godot      ``shader_type ...; void fragment()``         ``UV``, ``TIME``, ``COLOR``/``ALBEDO``..
function   ``--entry NAME``: any function               its parameters become uniforms
=========  ===========================================  ==================================

Each convention is data: the globals it provides (declared as GLSL, so the type checker,
both interpreters and every printer read them like the author's own), its uniforms' *roles*
(which frame input of clbl.scene.inputs a uniform of that name reads), the ``#version`` a
source without one is read as, and an entry *wrapper*: a provided function
``vec4 clbl_main(vec2 uv)`` that sets the inputs from clbl's texture coordinate ``uv`` (pixel
coordinates are ``uv · canvas``), calls the author's entry and returns its colour.  The
export (clbl.export.conventions) writes the band-limited shader back the same way.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from clbl.lang import ast
from clbl.lang import types as T
from clbl.scene.inputs import (DEFAULT_CANVAS, DEFAULT_CANVAS_SPAN, ENTRY_TYPES, frame_value)
from clbl.source import Version
from clbl.source.errors import (ShaderError, ShaderNameError, ShaderTypeError, ShaderWarning, Span,
                                UnsupportedError)

WRAPPER = "clbl_main"
MAX_CANVAS = 16384  # pixels a side (GL's usual maximum texture size)
CONSTANTS = {"PI": 3.141592653589793, "TAU": 6.283185307179586, "E": 2.718281828459045}
# frame inputs a uniform may read with fewer components (u_resolution is resolution.xy)
_ROLE_TYPES = {"time": ("float",), "resolution": ("vec2", "vec3"), "mouse": ("vec2", "vec4"),
               "time_delta": ("float",), "frame": ("int", "float"), "frame_rate": ("float",),
               "date": ("vec4",)}
# names glsl and three.js shaders give the frame inputs (The Book of Shaders: u_time, ...)
_COMMON_ROLES = {
    **dict.fromkeys(("u_time", "uTime", "time", "iTime", "iGlobalTime", "u_Time"), "time"),
    **dict.fromkeys(("u_resolution", "uResolution", "resolution", "iResolution",
                     "u_Resolution"), "resolution"),
    **dict.fromkeys(("u_mouse", "uMouse", "mouse", "iMouse"), "mouse"),
    **dict.fromkeys(("u_delta", "u_timeDelta", "iTimeDelta"), "time_delta"),
    **dict.fromkeys(("u_frame", "iFrame"), "frame"),
    "iFrameRate": "frame_rate",
    **dict.fromkeys(("u_date", "iDate"), "date"),
}


@dataclass(frozen=True)
class Provided:
    """A global a convention declares: ``storage`` as in clbl.lang.ast.STORAGES (``in``: set
    by the wrapper, read-only to the author); ``role``: the frame input a uniform reads."""

    name: str
    ty: str
    storage: str
    role: str = ""

    def declaration(self) -> str:
        if self.storage == "const":
            return f"const float {self.name} = {CONSTANTS[self.name]!r};"
        return f"{self.storage + ' ' if self.storage else ''}{self.ty} {self.name};"


def _uniforms(roles: Mapping[str, str], types: Mapping[str, str]) -> tuple[Provided, ...]:
    return tuple(Provided(n, types[n], "uniform", roles.get(n, "")) for n in types)


@dataclass(frozen=True)
class Convention:
    name: str
    title: str
    marks: str  # how clbl recognizes it, for messages
    version: Version = Version(100, "es")  # a source without #version is read as this
    roles: Mapping[str, str] = field(default_factory=dict)  # uniform name -> frame input
    provides: tuple[Provided, ...] = ()
    zero_uniforms: bool = False  # a uniform without a value is 0 (Godot), else 0 with a warning
    predefined: Mapping[str, str] = field(default_factory=dict)

    def provided(self, name: str) -> Provided | None:
        return next((p for p in self.provides if p.name == name), None)


_SHADERTOY_ROLES = {"iResolution": "resolution", "iTime": "time", "iGlobalTime": "time",
                    "iTimeDelta": "time_delta", "iFrame": "frame", "iFrameRate": "frame_rate",
                    "iMouse": "mouse", "iDate": "date"}
_SHADERTOY_TYPES = {"iResolution": "vec3", "iTime": "float", "iGlobalTime": "float",
                    "iTimeDelta": "float", "iFrame": "int", "iFrameRate": "float",
                    "iMouse": "vec4", "iDate": "vec4", **{f"iChannel{i}": "sampler2D"
                                                          for i in range(4)}}
_GODOT_COMMON = (Provided("UV", "vec2", "in"), Provided("FRAGCOORD", "vec4", "in"),
                 Provided("SCREEN_UV", "vec2", "in"), Provided("TIME", "float", "uniform", "time"),
                 Provided("SCREEN_TEXTURE", "sampler2D", "uniform"),
                 *(Provided(n, "float", "const") for n in CONSTANTS))
_GODOT_CANVAS = _GODOT_COMMON + (
    Provided("COLOR", "vec4", ""), Provided("SCREEN_PIXEL_SIZE", "vec2", "in"),
    Provided("TEXTURE_PIXEL_SIZE", "vec2", "in"), Provided("POINT_COORD", "vec2", "in"),
    Provided("NORMAL", "vec3", ""), Provided("NORMAL_MAP", "vec3", ""),
    Provided("NORMAL_MAP_DEPTH", "float", ""), Provided("TEXTURE", "sampler2D", "uniform"))
_GODOT_SPATIAL = _GODOT_COMMON + (
    Provided("UV2", "vec2", "in"), Provided("VIEW", "vec3", "in"), Provided("VERTEX", "vec3", "in"),
    Provided("FRONT_FACING", "bool", "in"), Provided("NORMAL", "vec3", ""),
    Provided("ALBEDO", "vec3", ""), Provided("ALPHA", "float", ""),
    *(Provided(n, "float", "") for n in (
        "METALLIC", "ROUGHNESS", "SPECULAR", "RIM", "RIM_TINT", "CLEARCOAT",
        "CLEARCOAT_ROUGHNESS", "ANISOTROPY", "SSS_STRENGTH", "AO", "AO_LIGHT_AFFECT",
        "NORMAL_MAP_DEPTH", "ALPHA_SCISSOR_THRESHOLD")),
    Provided("EMISSION", "vec3", ""), Provided("NORMAL_MAP", "vec3", ""),
    Provided("BACKLIGHT", "vec3", ""), Provided("ANISOTROPY_FLOW", "vec2", ""))

CLBL = Convention("clbl", "clbl's own", "float|vec3 shade(vec2 uv, ...) of scene inputs")
SHADERTOY = Convention(
    "shadertoy", "Shadertoy (Image tab)", "void mainImage(out vec4 fragColor, in vec2 fragCoord)",
    Version(300, "es"), _SHADERTOY_ROLES, _uniforms(_SHADERTOY_ROLES, _SHADERTOY_TYPES))
GLSL = Convention("glsl", "a GLSL fragment shader (The Book of Shaders, glslViewer, ...)",
                  "void main() writing gl_FragColor or an out vec4", Version(100, "es"),
                  _COMMON_ROLES, (Provided("gl_FragCoord", "vec4", "in"),
                                  Provided("gl_FrontFacing", "bool", "in")))
THREEJS = Convention("threejs", "a three.js ShaderMaterial fragment shader",
                     "void main() with varying vec2 vUv", Version(300, "es"), _COMMON_ROLES,
                     GLSL.provides)
GODOT = Convention("godot", "a Godot shader (.gdshader)",
                   "shader_type canvas_item|spatial; void fragment()", Version(450, "core"),
                   {"TIME": "time"}, _GODOT_CANVAS, zero_uniforms=True,
                   predefined={"RENDERER_COMPATIBILITY": "0", "RENDERER_MOBILE": "1",
                               "RENDERER_FORWARD_PLUS": "2", "CURRENT_RENDERER": "2"})
FUNCTION = Convention("function", "a function of a library or node (chosen with --entry)",
                      "--entry NAME: a function of a vec2 or vec3 coordinate returning float, "
                      "vec3 or vec4 (or writing out parameters)",
                      roles=_COMMON_ROLES)  # a parameter named time is the scene's time
CONVENTIONS = {c.name: c for c in (CLBL, SHADERTOY, GLSL, THREEJS, GODOT, FUNCTION)}


def provider_note(name: str) -> str | None:
    """For an undeclared name: which convention provides it, and how to read a shader so."""
    owners = [c for c in CONVENTIONS.values() if c.provided(name)] + [
        c for c in (SHADERTOY,) if name in ("iChannelTime", "iChannelResolution", "iSampleRate")]
    if name in _COMMON_ROLES and not owners:
        owners = [GLSL]
    godot_only = {p.name for p in _GODOT_SPATIAL} - {p.name for p in GODOT.provides}
    if name in godot_only:
        return f"{name!r} is Godot's in spatial shaders (shader_type spatial;)"
    if not owners:
        return None
    c = owners[0]
    if name in ("iChannelTime", "iChannelResolution", "iSampleRate"):
        return f"{name!r} is Shadertoy's, for its channels and sound, which clbl does not support"
    declare = (f"declared as 'uniform {_role_type(name)} {name};' it reads the scene's "
               f"{_COMMON_ROLES[name]}" if name in _COMMON_ROLES else "")
    if c is GLSL:
        return declare + " (docs/conventions.md)"
    text = (f"{name!r} is provided by {c.title} ({c.marks}); read the shader that way with "
            f"--convention {c.name}")
    return text + (f"; in a GLSL main(), {declare}" if declare else "")


def _role_type(name: str) -> str:
    return _ROLE_TYPES[_COMMON_ROLES[name]][-1 if name.startswith("i") else 0]


# ---------------------------------------------------------------- choosing one

@dataclass(frozen=True)
class Choice:
    """The convention a program is read in, and its entry: the function clbl type-checks as
    the entry (``shade`` or the wrapper), and the author's (``mainImage``, ``main``, ...)."""

    convention: Convention
    author_entry: str
    output: str | None = None  # the function convention: the out parameter that is the colour


def choose(program: ast.Program, convention: str | None = None, entry: str | None = None,
           output: str | None = None) -> Choice:
    """The convention ``program`` is written in (``convention`` forces one), with its entry."""
    functions = program.functions
    origin = program.filename  # the file is to blame, not a line of it
    if convention is not None:
        if convention not in CONVENTIONS:
            raise ShaderError(f"unknown convention {convention!r}; known: "
                              f"{', '.join(CONVENTIONS)}", filename=origin)
        conv = CONVENTIONS[convention]
        return Choice(conv, entry or _default_entry(conv, program, origin), output)
    if entry is not None:
        fn = program.entry_function(entry)
        if fn is None:
            raise ShaderNameError(f"no function {entry!r} (--entry); functions: "
                                  f"{', '.join(functions) or 'none'}", filename=origin)
        for conv in (SHADERTOY, GODOT):
            if entry == _default_entry(conv, program, None):
                return Choice(conv, entry, output)
        if entry == "main" and not fn.params:
            return Choice(_glsl_kind(program), entry, output)
        # (an overloaded entry is called by the function convention's wrapper, which picks
        # the definition of its coordinate)
        native = _native(fn) and len(program.definitions(entry)) == 1
        return Choice(CLBL if native else FUNCTION, entry, output)
    found = _detect(program)
    if len(found) == 1:
        return Choice(found[0], _default_entry(found[0], program, origin), output)
    if not found:
        raise ShaderNameError(
            "no entry function clbl knows (mainImage, main, fragment with shader_type, "
            "shade): name one with --entry NAME (any function of a coordinate), or the "
            f"convention with --convention ({', '.join(CONVENTIONS)}; docs/conventions.md)",
            filename=origin)
    names = " and ".join(f"{c.name} ({c.marks})" for c in found)
    raise ShaderNameError(f"the shader could be {names}; say which with --convention "
                          f"{found[0].name} or --entry", filename=origin)


def _detect(program: ast.Program) -> list[Convention]:
    functions = program.functions
    if program.headers("shader_type"):
        return [GODOT]
    if "main" in functions:
        return [_glsl_kind(program)]  # what GL runs, even where main calls mainImage
    if "mainImage" in functions:
        return [SHADERTOY]  # (its helpers may be called anything, shade too)
    return [CLBL] if "shade" in functions else []


def _glsl_kind(program: ast.Program) -> Convention:
    vuv = any(g.decl.name == "vUv" and g.storage == "in" for g in program.globals)
    return THREEJS if vuv else GLSL


def _native(fn: ast.Function) -> bool:
    return fn.return_type in ("float", "vec3") and all(
        ENTRY_TYPES.get(p.name) == p.type_name and not p.writes for p in fn.params)


def _default_entry(conv: Convention, program: ast.Program, origin: str | None) -> str:
    name = {"clbl": "shade", "shadertoy": "mainImage", "glsl": "main", "threejs": "main",
            "godot": "fragment"}.get(conv.name)
    if name is None and origin is not None:
        raise ShaderNameError("the function convention needs --entry NAME: the function "
                              "whose value is the colour", filename=origin)
    return name or ""


# ---------------------------------------------------------------- the wrapper

@dataclass(frozen=True)
class SourceOptions:
    """How the author's source is read: its convention and entry (detected when None), the
    colour output of a function-convention entry, uniform values (name → components), the
    canvas in pixels, and the preprocessor's -D macros and -I include directories."""

    convention: str | None = None
    entry: str | None = None
    output: str | None = None
    uniforms: Mapping[str, tuple] = field(default_factory=dict)
    canvas: tuple[int, int] = DEFAULT_CANVAS
    defines: Mapping[str, str] = field(default_factory=dict)
    include_dirs: tuple = ()
    span: float = DEFAULT_CANVAS_SPAN  # texture-coordinate units the canvas covers


def godot_kind(program: ast.Program) -> str:
    header = program.headers("shader_type")
    return header[0].words[0] if header else "canvas_item"


def provides(choice: Choice, program: ast.Program) -> tuple[Provided, ...]:
    conv = choice.convention
    if conv is GODOT:
        kind = godot_kind(program)
        if kind not in ("canvas_item", "spatial"):
            span = program.headers("shader_type")[0].span
            raise ShaderError(f"shader_type {kind}: clbl reads canvas_item and spatial shaders "
                              "(a fragment() computing a colour)", span)
        return _GODOT_CANVAS if kind == "canvas_item" else _GODOT_SPATIAL
    if conv is FUNCTION:
        fn = _author_function(choice, program)
        coord = coordinate(fn)
        return tuple(Provided(p.name, p.type_name, "uniform") for p in fn.params
                     if p is not coord and not p.writes)
    provided = conv.provides + implicit_uniforms(choice, program)
    if conv in (GLSL, THREEJS) and output_variable(program) is None:
        provided += (Provided("gl_FragColor", "vec4", ""),)
    return provided


def implicit_uniforms(choice: Choice, program: ast.Program) -> tuple[Provided, ...]:
    """Shadertoy's uniforms a GLSL ``main()`` reads without declaring them: Shadertoy ran
    ``void main()`` writing gl_FragColor before mainImage (2015), and the players and
    collections of such shaders declare iResolution, iGlobalTime, ... themselves."""
    if choice.convention not in (GLSL, THREEJS):
        return ()
    declared = {g.decl.name for g in program.globals} | set(program.functions)
    used = ast.referenced(program)
    return tuple(p for p in SHADERTOY.provides if p.name in used and p.name not in declared)


def with_declarations(text: str, provided) -> str:
    """``text`` with ``provided``'s declarations before its first line of code (after its
    #version, #ifdef GL_ES ... precision ... #endif, comments and blank lines), where a player
    that provides them puts them."""
    if not provided:
        return text
    lines, at, in_comment = text.split("\n"), 0, False
    for at, line in enumerate(lines):
        code = line.strip()
        if in_comment:
            in_comment = "*/" not in code
        elif code.startswith("/*"):
            in_comment = "*/" not in code
        elif code and not code.startswith(("#", "//", "precision ")):
            break
    else:
        at = len(lines)
    return "\n".join(lines[:at] + [p.declaration() for p in provided] + lines[at:])


def uses_canvas(conv: Convention) -> bool:
    """Whether the convention's coordinates are a canvas's (pixels, or UV over it), which
    covers ``SourceOptions.span`` texture units; a function's coordinate is the texture
    coordinate itself, as clbl's own entry's."""
    return conv not in (CLBL, FUNCTION)


def _author_function(choice: Choice, program: ast.Program) -> ast.Function:
    """The definition the author's entry names; an error where the shader has none."""
    fn = program.entry_function(choice.author_entry)
    if fn is None:
        conv = choice.convention
        raise ShaderNameError(f"no {choice.author_entry}() in the shader, the entry of "
                              f"{conv.title} ({conv.marks})", filename=program.filename)
    return fn


def wrapper_source(choice: Choice, program: ast.Program, options: SourceOptions) -> str:
    """The provided declarations and the entry wrapper ``vec4 clbl_main(vec2 uv)``, as GLSL:
    the canvas coordinate is uv / span, a pixel that times the canvas."""
    conv = choice.convention
    w, h = (f"{float(c)!r}" for c in options.canvas)
    scale = f"{1.0 / options.span!r}"
    pixels = f"uv * {scale} * vec2({w}, {h})"
    decls = [p.declaration() for p in provides(choice, program)]
    if conv is CLBL:
        return ""
    fn = _author_function(choice, program)
    if conv is SHADERTOY:
        _signature(fn, [("out", "vec4"), ("in", "vec2")], "void", conv)
        body = [f"mainImage(clbl_color, {pixels});", "return clbl_color;"]
        body.insert(0, "vec4 clbl_color;")
    elif conv in (GLSL, THREEJS):
        _signature(fn, [], "void", conv)
        out = output_variable(program)
        uv_input = uv_varying(program)
        body = [f"gl_FragCoord = vec4({pixels}, 0.5, 1.0);", "gl_FrontFacing = true;"]
        body += [f"{uv_input.decl.name} = uv * {scale};"] if uv_input else []
        body += ["main();", _as_vec4(out.decl.name if out else "gl_FragColor",
                                     out.decl.type_name if out else "vec4")]
    elif conv is GODOT:
        _signature(fn, [], "void", conv)
        _no_vertex_varyings(program)
        body = [f"UV = uv * {scale};", "SCREEN_UV = UV;", f"FRAGCOORD = vec4({pixels}, 0.5, 1.0);"]
        if godot_kind(program) == "canvas_item":
            body += [f"SCREEN_PIXEL_SIZE = 1.0 / vec2({w}, {h});",
                     f"TEXTURE_PIXEL_SIZE = 1.0 / vec2({w}, {h});", "POINT_COORD = UV;",
                     "COLOR = vec4(1.0);", "NORMAL = vec3(0.0, 0.0, 1.0);", "fragment();",
                     "return COLOR;"]
        else:
            body += ["UV2 = UV;", "VIEW = vec3(0.0, 0.0, 1.0);", "VERTEX = vec3(0.0);",
                     "FRONT_FACING = true;", "NORMAL = vec3(0.0, 0.0, 1.0);",
                     "ALBEDO = vec3(1.0);", "ALPHA = 1.0;", "fragment();",
                     "return vec4(ALBEDO, ALPHA);"]
    else:
        body = _function_call(choice, fn, program)
    ret = colour_type(choice, program)
    lines = decls + [f"{ret} {WRAPPER}(vec2 uv)", "{"] + [f"    {b}" for b in body] + ["}"]
    return "\n".join(lines) + "\n"


def _no_vertex_varyings(program: ast.Program) -> None:
    """Godot's vertex() runs per vertex, before fragment(): clbl draws fragment() alone, so a
    varying vertex() writes would have no value; say so at vertex() (not at the assignment,
    whose "read-only input" is a consequence)."""
    vertex = program.functions.get("vertex")
    if vertex is None:
        return
    varyings = {g.decl.name for g in program.globals if g.storage == "in"}
    written = sorted(varyings & ast.referenced(vertex))
    if written:
        raise UnsupportedError(
            f"vertex() sets the varying {written[0]!r}: clbl runs a Godot shader's fragment() "
            f"alone, on its own surfaces, so vertex() never runs; compute {written[0]} in "
            "fragment() from UV (or VERTEX) instead", vertex.span)


def _signature(fn: ast.Function, params, ret: str, conv: Convention):
    got = [(p.qualifier, p.type_name) for p in fn.params]
    if fn.return_type != ret or got != params:
        raise ShaderTypeError(f"{fn.name}() must be {conv.marks} to be the entry of "
                              f"{conv.title}", fn.span)


def vec4_of(value: str, ty: str) -> str:
    """GLSL of a colour of type ``ty`` as an RGBA vec4."""
    return {"vec4": value, "vec3": f"vec4({value}, 1.0)",
            "float": f"vec4(vec3({value}), 1.0)"}[ty]


def _as_vec4(name: str, ty: str) -> str:
    return f"return {vec4_of(name, ty)};"


def output_variable(program: ast.Program) -> ast.GlobalVar | None:
    """A GLSL 3 shader's declared colour output (its first ``out`` global)."""
    outs = [g for g in program.globals if g.storage == "out"]
    for g in outs:
        if g.decl.type_name not in ("vec4", "vec3", "float"):
            raise ShaderTypeError(f"output {g.decl.name!r} is {g.decl.type_name}; clbl reads a "
                                  "vec4, vec3 or float colour", g.span)
    return outs[0] if outs else None


def uv_varying(program: ast.Program) -> ast.GlobalVar | None:
    """The input that is the texture coordinate: the one vec2 input, or the one of several
    named like one (vUv, v_uv, uv, texCoord)."""
    ins = [g for g in program.globals if g.storage == "in"]
    for g in ins:
        if g.decl.type_name != "vec2":
            raise ShaderNameError(f"input {g.decl.name!r} ({g.decl.type_name}): clbl's scene "
                                  "gives a fragment shader one input, the texture coordinate "
                                  "(a vec2 such as vUv)", g.span)
    if len(ins) <= 1:
        return ins[0] if ins else None
    named = [g for g in ins if g.decl.name.lower().replace("_", "") in (
        "vuv", "uv", "texcoord", "vtexcoord", "texcoord0", "vtexcoord0")]
    if len(named) == 1:
        return named[0]
    raise ShaderNameError(f"{len(ins)} vec2 inputs ({', '.join(g.decl.name for g in ins)}): "
                          "clbl feeds one, the texture coordinate; name it vUv", ins[1].span)


def coordinate(fn: ast.Function) -> ast.Param:
    for p in fn.params:
        if not p.writes and p.type_name in ("vec2", "vec3"):
            return p
    raise ShaderTypeError(f"{fn.name}() takes no vec2 or vec3 coordinate for clbl to feed "
                          "(the function convention needs one)", fn.span)


def _chosen_output(choice: Choice, fn: ast.Function) -> tuple[str, str]:
    """The function convention's colour: the wrapper's local holding it, and its type."""
    outs = [p for p in fn.params if p.writes]
    colour_types = ("float", "vec3", "vec4")
    if choice.output is not None:
        chosen = next((p for p in outs if p.name == choice.output), None)
        if chosen is None:
            raise ShaderNameError(f"--output {choice.output}: {fn.name}() has no out parameter "
                                  f"of that name (out: {', '.join(p.name for p in outs) or 'none'})",
                                  fn.span)
        name, ty = f"clbl_out_{chosen.name}", chosen.type_name
    elif fn.return_type != "void":
        name, ty = "clbl_ret", fn.return_type
    else:
        colour = [p for p in outs if p.type_name in colour_types]
        if not colour:
            raise ShaderTypeError(f"{fn.name}() returns nothing and writes no float, vec3 or "
                                  "vec4 out parameter: there is no colour to band-limit", fn.span)
        name, ty = f"clbl_out_{colour[0].name}", colour[0].type_name
    if ty not in colour_types:
        raise ShaderTypeError(f"{fn.name}()'s value is {ty}; clbl band-limits a float, vec3 or "
                              "vec4 colour", fn.span)
    return name, ty


def colour_type(choice: Choice, program: ast.Program) -> str:
    """The type of the colour the author's entry computes (the wrapper returns it)."""
    if choice.convention is FUNCTION:
        return _chosen_output(choice, _author_function(choice, program))[1]
    return "vec4"


def _function_call(choice: Choice, fn: ast.Function, program: ast.Program) -> list[str]:
    coord = coordinate(fn)
    args, body = [], []
    for p in fn.params:
        if p is coord:
            args.append("uv" if p.type_name == "vec2" else "vec3(uv, 0.0)")
        elif p.writes:
            body.append(f"{p.type_name} clbl_out_{p.name};")
            args.append(f"clbl_out_{p.name}")
        else:
            args.append(p.name)
    call = f"{fn.name}({', '.join(args)})"
    name, ty = _chosen_output(choice, fn)
    if name == "clbl_ret":
        call = f"{fn.return_type} clbl_ret = {call}"
    return body + [f"{call};", f"return {name};"]


# ---------------------------------------------------------------- uniforms' values

@dataclass(frozen=True)
class UniformValue:
    """What a uniform reads: the scene's ``time`` input, or components (its role's, given,
    written in the source, or Godot's 0), with where the value came from."""

    name: str
    ty: str
    value: tuple | None  # None: the scene input ``input``
    source: str  # "role", "given", "source", "zero", "unused", "unset" (GL's 0)
    role: str = ""
    input: str = ""


def uniform_values(choice: Choice, uniforms, options: SourceOptions,
                   initial: Mapping[str, tuple | None], used=None) -> dict[str, UniformValue]:
    """Every non-sampler uniform's value.  ``uniforms``: the checked globals of storage
    uniform; ``initial``: the components of those with a constant initializer; ``used``: the
    names the program reads (a uniform it never reads needs no value: 0)."""
    conv = choice.convention
    unknown = set(options.uniforms) - {g.name for g in uniforms}
    if unknown:
        names = ", ".join(g.name for g in uniforms if not T.is_sampler(g.ty)) or "none"
        raise ShaderError(f"--uniform {sorted(unknown)[0]}: the shader has no such uniform "
                          f"(uniforms: {names})")
    out = {}
    for g in uniforms:
        if T.is_sampler(g.ty):
            continue
        role = conv.roles.get(g.name, "")
        if role and g.ty not in _ROLE_TYPES[role]:
            role = ""  # a uniform of that name but another type is the author's own
        given = options.uniforms.get(g.name)
        if role == "time":
            if given is not None:
                raise ShaderError(f"--uniform {g.name}: it is the scene's time, the same as the "
                                  "time of each view (docs/conventions.md)", g.span)
            out[g.name] = UniformValue(g.name, g.ty, None, "role", role, "time")
        elif role == "resolution" and given is not None:
            raise ShaderError(f"--uniform {g.name}: it is the canvas; set it with --canvas WxH "
                              "(YAML: source.canvas)", g.span)
        elif given is not None:
            out[g.name] = UniformValue(g.name, g.ty, _components(given, g, g.span), "given", role)
        elif role:
            full = frame_value(role, options.canvas)
            out[g.name] = UniformValue(g.name, g.ty, _typed(full[:T.size(g.ty)], g.ty), "role",
                                       role)
        elif g.name in initial:
            out[g.name] = UniformValue(g.name, g.ty, initial[g.name], "source")
        elif conv.zero_uniforms:
            out[g.name] = UniformValue(g.name, g.ty, _typed((0,) * T.size(g.ty), g.ty), "zero")
        elif used is not None and g.name not in used:
            out[g.name] = UniformValue(g.name, g.ty, _typed((0,) * T.size(g.ty), g.ty),
                                       "unused")
        else:
            # GL's own value for a uniform the application never sets: three.js leaves a
            # ShaderMaterial's undeclared uniforms so, and authors test for it
            # (`uFrequency > 0.0 ? uFrequency : 10.0`)
            # (unset_warning says so where the shader is read)
            out[g.name] = UniformValue(g.name, g.ty, _typed((0,) * T.size(g.ty), g.ty), "unset")
    return out


def unset_warning(g) -> ShaderWarning:
    """The warning at the declaration of a uniform ``g`` that reads GL's 0 (uniform_values)."""
    return ShaderWarning(
        f"uniform {g.name!r} has no value: it reads 0, as GL leaves a uniform the application "
        f"never sets; give it one in the source ('uniform {g.ty} {g.name} = ...;'), with "
        f"--uniform {g.name}=VALUE, or in the YAML's source.uniforms", g.span)


def _typed(values, ty: str) -> tuple:
    if ty in ("int",):
        return tuple(int(v) for v in values)
    if ty == "bool":
        return tuple(bool(v) for v in values)
    return tuple(float(v) for v in values)


def _components(given, g, span: Span) -> tuple:
    values = tuple(given) if isinstance(given, (tuple, list)) else (given,)
    n = T.size(g.ty)
    if len(values) == 1 and n > 1:
        values = values * n
    if len(values) != n:
        raise ShaderError(f"--uniform {g.name}: {g.ty} takes {n} numbers, got {len(values)}",
                          span)
    for v in values:
        ok = isinstance(v, bool) if g.ty == "bool" else (
            isinstance(v, (int, float)) and not isinstance(v, bool) and (
                g.ty != "int" or float(v).is_integer()))
        if not ok or (isinstance(v, float) and not abs(v) < 3.4e38):
            raise ShaderError(f"--uniform {g.name}: {v!r} is not a finite {g.ty} value", span)
    return _typed(values, g.ty)


def parse_uniform(text: str) -> tuple[str, tuple]:
    """``NAME=1,0.5,0`` (or ``true``/``false``) → (name, components)."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name.isidentifier():
        raise ValueError(f"expected NAME=VALUE such as u_scale=4 or tint=1,0.5,0, got {text!r}")
    parts: list[bool | int | float] = []
    for word in value.split(","):
        word = word.strip().lower()
        if word in ("true", "false"):
            parts.append(word == "true")
            continue
        try:
            number = float(word)
        except ValueError:
            raise ValueError(f"{name}: {word!r} is not a number") from None
        parts.append(int(number) if number.is_integer() and "." not in word and "e" not in word
                     else number)
    return name, tuple(parts)
