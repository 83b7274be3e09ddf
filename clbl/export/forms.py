"""The export forms of a band-limited shader, per target (:data:`TARGETS`).

GLSL:
- ``shade_bl.glsl``: ``shade_bl(uv, sigma, ...)`` and the library functions it uses;
- ``shade_bl.330.frag`` / ``shade_bl.300es.frag``: fragment shaders computing sigma from
  screen-space derivatives under clbl's footprint convention (docs/primitives.md):
  σ_s = σ_px·sqrt((∂s/∂x)² + (∂s/∂y)²), likewise t, with σ_px = 0.5 pixel;
- ``shadertoy.glsl``: ``mainImage`` drawing clbl's receding plane (default camera).

HLSL: ``shade_bl.hlsl`` (an include: the functions) and ``shade_bl.ps.hlsl`` (a pixel shader
``clbl_ps`` taking the interpolated inputs, sigma from ``ddx``/``ddy``).
WGSL: ``shade_bl.wgsl`` (the functions) and ``shade_bl.frag.wgsl`` (a ``@fragment`` entry
``clbl_fs``, sigma from ``dpdx``/``dpdy``).

The compute entries (:func:`compute_source`) evaluate ``shade_bl`` on per-pixel inputs laid out
as the OpenCL harness lays them out (clbl.scene.inputs), for the tests that hold every target to
the OpenCL render.

The pixel filter width is the constant ``CLBL_SIGMA_PX``: GLSL ES 3.00 allows no
uniform initializers, and a uniform left unset would silently disable filtering.
"""

from __future__ import annotations

import math
from enum import StrEnum

from clbl.codegen.glsl import (INPUT_TYPES, GLSLTarget, entry_inputs, entry_params, float_literal,
                               inputs_of, library)
from clbl.codegen.hlsl import HLSLTarget
from clbl.codegen.wgsl import WGSLTarget
from clbl.export.conventions import convention_files, footprint_statements
from clbl.ir import nodes as N
from clbl.ir.mapper import uniforms_of
from clbl.ir.specialize import fold_uniforms
from clbl.lang import types as T
from clbl.scene import Camera, camera_basis
from clbl.scene.inputs import ENTRY_TYPES, SLOT_COUNT, SLOTS

class Target(StrEnum):
    """What ``clbl export --target`` names: the band-limited shader in the convention its source
    came in, or in a language of its own (a str whose value is that name)."""

    SOURCE = "source"
    GLSL = "glsl"
    HLSL = "hlsl"
    WGSL = "wgsl"

    @classmethod
    def parse(cls, name: str) -> Target:
        try:
            return cls(name)
        except ValueError:
            raise ValueError(f"unknown export target {name!r}; known: "
                             f"{', '.join(t.value for t in cls)}") from None


#: export language -> its printer
TARGETS = {Target.GLSL: GLSLTarget, Target.HLSL: HLSLTarget, Target.WGSL: WGSLTarget}

SIGMA_PX = 0.5


def _varyings(root: N.Expr) -> list[str]:
    """The inputs the vertex stage passes on (the footprint is the fragment's own)."""
    return [i for i in inputs_of(root) if i not in ("uv", "time") and i in ENTRY_TYPES]


def _call(root: N.Expr, uv: str, sigma: str, names: dict[str, str]) -> str:
    """``shade_bl(...)`` of the entry's names for its inputs (a uniform: its own name)."""
    args = [uv, sigma] + [names.get(n, n) for n, _ in entry_params(root)[2:]]
    value = f"shade_bl({', '.join(args)})"
    return f"vec4(vec3({value}), 1.0)" if T.size(root.ty) == 1 else f"vec4({value}, 1.0)"


def _sigma_from_derivatives(uv: str) -> str:
    return "".join(f"    {line}\n" for line in footprint_statements(uv))


def fragment(root: N.Expr, version: str, header: str = "") -> str:
    """A complete fragment shader; ``version`` is "330 core" or "300 es"."""
    es = version.endswith("es")
    varyings = _varyings(root)
    lines = [f"#version {version}"]
    if es:
        lines += ["precision highp float;", "precision highp int;"]
    lines += [f"// {line}" for line in header.splitlines()]
    lines += ["// Texture coordinates (and other inputs) interpolated from the vertex shader.",
              "in vec2 v_uv;"]
    lines += [f"in {INPUT_TYPES[v]} v_{v};" for v in varyings]
    if "time" in inputs_of(root):
        lines.append("uniform float u_time;")
    lines += glsl_uniforms(root, initializers=not es)
    lines += ["out vec4 frag_color;",
              f"const float CLBL_SIGMA_PX = {SIGMA_PX:.1f};  // std. dev. of the pixel filter, px",
              "", library(root)]
    names = {v: f"v_{v}" for v in varyings} | {"time": "u_time"}
    lines += ["void main()", "{", _sigma_from_derivatives("v_uv").rstrip("\n"),
              f"    frag_color = {_call(root, 'v_uv', 'sigma', names)};", "}"]
    return "\n".join(lines) + "\n"


def _value_text(target, u: N.Uniform) -> str:
    kind = "float" if T.is_float(u.ty) else u.ty
    parts = [target.literal_text(v, kind) for v in u.value]
    return parts[0] if len(parts) == 1 else f"{target.type_name(u.ty)}({', '.join(parts)})"


def glsl_uniforms(root: N.Expr, initializers: bool = True) -> list[str]:
    """GLSL declarations of ``root``'s uniforms, at clbl's values where GLSL allows an
    initializer (desktop GLSL; not GLSL ES), else with them in a comment."""
    target = GLSLTarget()
    out = []
    for u in uniforms_of(root):
        value = _value_text(target, u)
        out.append(f"uniform {u.ty} {u.name} = {value};" if initializers else
                   f"uniform {u.ty} {u.name};  // clbl rendered it at {value}")
    return out


def shadertoy_inputs(camera: Camera) -> dict[str, str]:
    """The GLSL expression of each scene input inside ``mainImage`` (clbl.scene.inputs)."""
    g = float_literal
    light = ", ".join(g(v) for v in camera.light_dir)
    return {"uv": "uv", "sigma": "sigma", "sigma_st": "sigma_st", "position": "position",
            "normal": "vec3(0.0, 0.0, 1.0)", "view_dir": "normalize(-d)",
            "light_dir": f"normalize(vec3({light}))", "time": "iTime"}


def shadertoy(root: N.Expr, camera: Camera = Camera(), header: str = "") -> str:
    """``mainImage`` drawing the receding plane of clbl's default scene (its uniforms at clbl's
    values: Shadertoy sets only its own)."""
    root = fold_uniforms(root)
    c, f, r, u = (tuple(float(x) for x in v) for v in camera_basis(camera))
    k = 2.0 * math.tan(math.radians(camera.fov_deg) / 2.0)
    co, si = math.cos(math.radians(camera.rotation_deg)), math.sin(math.radians(camera.rotation_deg))
    g = float_literal  # always a float literal: GLSL ES has no implicit int -> float

    def vec(v):
        return f"vec3({g(v[0])}, {g(v[1])}, {g(v[2])})"

    names = shadertoy_inputs(camera)
    body = f"""
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{{
    // clbl's scene: a pinhole camera over the plane z = 0 (y up on screen here).
    vec2 p = (fragCoord - 0.5 * iResolution.xy) * ({g(k)} / iResolution.y);
    vec3 d = {vec(f)} + p.x * {vec(r)} + p.y * {vec(u)};
    if (d.z >= 0.0) {{ fragColor = vec4(0.0, 0.0, 0.0, 1.0); return; }}  // sky
    vec3 position = {vec(c)} - ({g(c[2])} / d.z) * d;
    position.z = 0.0;
    vec2 q = position.xy;
    vec2 uv = {g(camera.texture_scale)} * vec2({g(co)} * q.x - {g(si)} * q.y,
                        {g(si)} * q.x + {g(co)} * q.y) + vec2({g(camera.offset[0])}, {g(camera.offset[1])});
{_sigma_from_derivatives("uv")}    fragColor = {_call(root, "uv", "sigma", names)};
}}
"""
    head = "".join(f"// {line}\n" for line in header.splitlines())
    return (f"{head}const float CLBL_SIGMA_PX = {SIGMA_PX:.1f};  // pixel filter std. dev., px\n\n"
            + library(root) + body)


def _head(header: str) -> str:
    return "".join(f"// {line}\n" for line in header.splitlines())


def _components(value: str, root: N.Expr) -> list[str]:
    n = T.size(root.ty)
    return [value] * 3 if n == 1 else [f"{value}.{'xyz'[i]}" for i in range(3)]


def _stage_entry(root: N.Expr, target, header: str, globals_: str, struct: str, param: str,
                 entry: str, field, reads: dict[str, str]) -> str:
    """A fragment entry of ``target``'s language taking the vertex stage's interpolated inputs
    and computing the footprint from the derivatives of their uv, after the module-scope
    ``globals_`` and the library.  ``struct``: the inputs' struct, ``param`` the name of the
    ``entry``'s parameter of that type; ``field(location, name, type)``: a member's
    declaration (location -1: the position); ``reads``: how the entry reads the other inputs
    (time, uniforms)."""
    varyings = _varyings(root)
    members = [field(-1, "clbl_position", "vec4"), field(0, "uv", "vec2")] + [
        field(i + 1, v, INPUT_TYPES[v]) for i, v in enumerate(varyings)]
    names = {v: f"{param}.{v}" for v in ["uv", *varyings]} | reads
    args = ", ".join([names["uv"], "sigma"] + [names.get(v, v) for v in entry_inputs(root)[2:]])
    r, g, b = _components("c", root)
    body = footprint_statements(names["uv"], target) + [
        target.local("c", _ret(root), f"shade_bl({args})"),
        f"return {target.type_name('vec4')}({r}, {g}, {b}, 1.0);"]
    sigma_px = target.constant("CLBL_SIGMA_PX", "float", f"{SIGMA_PX:.1f}")
    return (_head(header) + f"{sigma_px}  // std. dev. of the pixel filter, px\n" + globals_
            + "\n" + library(root, target=target) + "\n"
            + f"struct {struct} {{\n" + "".join(f"    {m}\n" for m in members) + "};\n\n"
            + entry + " {\n" + "".join(f"    {line}\n" for line in body) + "}\n")


def hlsl_pixel_shader(root: N.Expr, header: str = "") -> str:
    """``clbl_ps``: the pixel shader an engine binds, inputs from the vertex stage."""
    target = HLSLTarget()

    def field(location, name, ty):
        semantic = "SV_Position" if location < 0 else f"TEXCOORD{location}"
        return f"{target.type_name(ty)} {name} : {semantic};"

    time = "float clbl_time;  // seconds, set by the engine (a $Globals constant)\n" \
        if "time" in inputs_of(root) else ""
    time += "".join(f"{target.type_name(u.ty)} {u.name};  // set by the engine; clbl rendered "
                    f"it at {_value_text(target, u)}\n" for u in uniforms_of(root))
    return _stage_entry(root, target, header, time, "ClblPixelIn", "i",
                        "float4 clbl_ps(ClblPixelIn i) : SV_Target", field, {"time": "clbl_time"})


def wgsl_fragment(root: N.Expr, header: str = "") -> str:
    """``clbl_fs``: the fragment entry a WebGPU pipeline binds, inputs from the vertex stage."""
    target = WGSLTarget()

    def field(location, name, ty):
        where = "@builtin(position)" if location < 0 else f"@location({location})"
        return f"{where} {name}: {target.type_name(ty)},"

    uniforms = uniforms_of(root)
    members = ([("time", "f32", "seconds")] if "time" in inputs_of(root) else []) + [
        (u.name, _wgsl_stored(target, u), f"clbl rendered it at {_value_text(target, u)}")
        for u in uniforms]
    buffer = ""
    if members:  # one uniform buffer, set by the engine
        buffer = ("struct ClblUniforms {\n" + "".join(f"    {n}: {t},  // {doc}\n"
                                                     for n, t, doc in members) + "};\n"
                  "@group(0) @binding(0) var<uniform> clbl_u: ClblUniforms;\n")
    reads = {"time": "clbl_u.time"} | {u.name: _wgsl_read(target, u) for u in uniforms}
    return _stage_entry(root, target, header, buffer, "ClblVaryings", "v",
                        "@fragment\nfn clbl_fs(v: ClblVaryings) -> @location(0) vec4<f32>",
                        field, reads)


def _wgsl_stored(target, u: N.Uniform) -> str:
    """A uniform's type in a WGSL uniform buffer (bool is not host-shareable: u32)."""
    return "u32" if u.ty == "bool" else target.type_name(u.ty)


def _wgsl_read(target, u: N.Uniform) -> str:
    return f"(clbl_u.{u.name} != 0u)" if u.ty == "bool" else f"clbl_u.{u.name}"


def _ret(root: N.Expr) -> str:
    return "float" if T.size(root.ty) == 1 else f"vec{T.size(root.ty)}"


def compute_source(root: N.Expr, target: str) -> str:
    """A compute entry ``clbl_cs`` (WGSL or HLSL) writing ``shade_bl`` of each point's inputs:
    binding 0 holds SLOT_COUNT floats per point at the harness's slots (clbl.scene.inputs),
    binding 1 receives the shader's channels per point.  Uniforms take clbl's values."""
    root = fold_uniforms(root)
    printer = TARGETS[Target.parse(target)]()
    channels = T.size(root.ty)
    inputs = entry_inputs(root)

    def read(name, index):
        return f"clbl_in[b + {SLOTS[name] + index}{'u' if target == 'wgsl' else ''}]"

    def value(name):
        n = T.size(INPUT_TYPES[name])
        parts = ", ".join(read(name, i) for i in range(n))
        return read(name, 0) if n == 1 else f"{printer.type_name(INPUT_TYPES[name])}({parts})"

    outs = ["c"] if channels == 1 else [f"c.{'xyz'[i]}" for i in range(channels)]
    unsigned = "u" if target == "wgsl" else ""  # WGSL indexes with u32
    body = [printer.local(v, INPUT_TYPES[v], value(v)) for v in inputs]
    body += [printer.local("c", _ret(root), f"shade_bl({', '.join(inputs)})")]
    body += [f"clbl_out[i * {channels}{unsigned} + {k}{unsigned}] = {o};"
             for k, o in enumerate(outs)]
    if target == "wgsl":
        head = ["@group(0) @binding(0) var<storage, read> clbl_in: array<f32>;",
                "@group(0) @binding(1) var<storage, read_write> clbl_out: array<f32>;",
                library(root, target=printer),
                "@compute @workgroup_size(64)",
                "fn clbl_cs(@builtin(global_invocation_id) id: vec3<u32>) {",
                "    let i = id.x;",
                f"    if (i >= arrayLength(&clbl_out) / {channels}u) {{ return; }}",
                f"    let b = i * {SLOT_COUNT}u;"]
    else:
        head = ["[[vk::binding(0, 0)]] StructuredBuffer<float> clbl_in;",
                "[[vk::binding(1, 0)]] RWStructuredBuffer<float> clbl_out;",
                library(root, target=printer),
                "[numthreads(64, 1, 1)]",
                "void clbl_cs(uint3 id : SV_DispatchThreadID)",
                "{",
                "    uint n, stride;",
                "    clbl_out.GetDimensions(n, stride);",
                "    uint i = id.x;",
                f"    if (i >= n / {channels}) return;",
                f"    uint b = i * {SLOT_COUNT};"]
    return "\n".join(head + [f"    {line}" for line in body]) + "\n}\n"


#: what ``clbl export`` writes unless told: the source's own convention, then each language
EXPORT_TARGETS = tuple(Target)


def export_all(root: N.Expr, header: str = "", targets=("glsl",), source=None) -> dict[str, str]:
    """File name → text of every export form of ``targets`` (of :data:`EXPORT_TARGETS`;
    "source" is the form of ``source``'s convention, clbl.export.conventions)."""
    targets = {Target.parse(t) for t in targets}
    head = _head(header)
    files: dict[str, str] = {}
    if Target.SOURCE in targets and source is not None:
        files |= convention_files(root, source, header)
    if Target.GLSL in targets:
        files |= {
            "shade_bl.glsl": head + library(root),
            "shade_bl.330.frag": fragment(root, "330 core", header),
            "shade_bl.300es.frag": fragment(root, "300 es", header),
            "shadertoy.glsl": shadertoy(root, header=header),
        }
    if Target.HLSL in targets:
        files |= {"shade_bl.hlsl": head + library(root, target=HLSLTarget()),
                  "shade_bl.ps.hlsl": hlsl_pixel_shader(root, header)}
    if Target.WGSL in targets:
        files |= {"shade_bl.wgsl": head + library(root, target=WGSLTarget()),
                  "shade_bl.frag.wgsl": wgsl_fragment(root, header)}
    return files
