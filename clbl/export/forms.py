"""The export forms of a band-limited shader.

- ``library``: ``shade_bl(uv, sigma, ...)`` and the primitives it uses;
- ``frag330`` / ``frag300es``: fragment shaders computing sigma from screen-space
  derivatives under clbl's footprint convention (method.md section 2):
  σ_s = σ_px·sqrt((∂s/∂x)² + (∂s/∂y)²), likewise t, with σ_px = 0.5 pixel;
- ``shadertoy``: ``mainImage`` drawing clbl's receding plane (default camera).

The pixel filter width is the constant ``CLBL_SIGMA_PX``: GLSL ES 3.00 allows no
uniform initializers, and a uniform left unset would silently disable filtering.
"""

from __future__ import annotations

import math

from clbl.codegen.glsl import INPUT_TYPES, float_literal, inputs_of, library
from clbl.ir import nodes as N
from clbl.lang import types as T
from clbl.scene import Camera, camera_basis

SIGMA_PX = 0.5


def _varyings(root: N.Expr) -> list[str]:
    return [i for i in inputs_of(root) if i not in ("uv", "sigma", "time")]


def _call(root: N.Expr, uv: str, sigma: str, names: dict[str, str]) -> str:
    args = [uv, sigma] + [names[i] for i in inputs_of(root) if i not in ("uv", "sigma")]
    value = f"shade_bl({', '.join(args)})"
    return f"vec4(vec3({value}), 1.0)" if T.size(root.ty) == 1 else f"vec4({value}, 1.0)"


def _sigma_from_derivatives(uv: str) -> str:
    return (f"    vec2 clbl_dx = dFdx({uv}), clbl_dy = dFdy({uv});\n"
            "    vec2 sigma = CLBL_SIGMA_PX * sqrt(clbl_dx * clbl_dx + clbl_dy * clbl_dy);\n")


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
    lines += ["out vec4 frag_color;",
              f"const float CLBL_SIGMA_PX = {SIGMA_PX:.1f};  // std. dev. of the pixel filter, px",
              "", library(root)]
    names = {v: f"v_{v}" for v in varyings} | {"time": "u_time"}
    lines += ["void main()", "{", _sigma_from_derivatives("v_uv").rstrip("\n"),
              f"    frag_color = {_call(root, 'v_uv', 'sigma', names)};", "}"]
    return "\n".join(lines) + "\n"


def shadertoy_inputs(camera: Camera) -> dict[str, str]:
    """The GLSL expression of each scene input inside ``mainImage`` (clbl.scene.inputs)."""
    g = float_literal
    light = ", ".join(g(v) for v in camera.light_dir)
    return {"uv": "uv", "sigma": "sigma", "position": "position",
            "normal": "vec3(0.0, 0.0, 1.0)", "view_dir": "normalize(-d)",
            "light_dir": f"normalize(vec3({light}))", "time": "iTime"}


def shadertoy(root: N.Expr, camera: Camera = Camera(), header: str = "") -> str:
    """``mainImage`` drawing the receding plane of clbl's default scene."""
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


def export_all(root: N.Expr, header: str = "") -> dict[str, str]:
    """File name → text of every export form."""
    head = "".join(f"// {line}\n" for line in header.splitlines())
    return {
        "shade_bl.glsl": head + library(root),
        "shade_bl.330.frag": fragment(root, "330 core", header),
        "shade_bl.300es.frag": fragment(root, "300 es", header),
        "shadertoy.glsl": shadertoy(root, header=header),
    }
