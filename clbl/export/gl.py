"""Headless OpenGL rendering of exported shaders (moderngl on Mesa through EGL),
on clbl's scene, to compare with the OpenCL render of the same shader.

``sigma="analytic"`` passes clbl's analytic footprint (kernels/glsl/scene.glsl);
``sigma="derivatives"`` derives it from dFdx/dFdy of uv as the exported
fragment shaders do.
"""

from __future__ import annotations

from importlib import resources
from typing import TYPE_CHECKING, cast

import numpy as np

from clbl.codegen.glsl import inputs_of, library
from clbl.export.conventions import footprint_statements
from clbl.ir import nodes as N
from clbl.ir.specialize import fold_uniforms
from clbl.lang import types as T
from clbl.scene import camera_params, header

if TYPE_CHECKING:
    import moderngl

_VERTEX = """#version 330 core
in vec2 in_pos;
void main() { gl_Position = vec4(in_pos, 0.0, 1.0); }
"""

_INPUTS = {"uv": "uv", "sigma": "sigma", "sigma_st": "sigma_st", "position": "position",
           "normal": "normal", "view_dir": "normalize(-clbl_ray(p))",
           "light_dir": "clbl_cam3(CLBL_CAM_LIGHT)", "time": "clbl_cam[CLBL_CAM_TIME]"}


def _kernel_file(name: str) -> str:
    return resources.files("clbl.kernels").joinpath(f"glsl/{name}").read_text()


def fragment_source(root: N.Expr, sigma: str, coverage: bool = False,
                    version: str = "330 core", offsets=None) -> str:
    """``coverage``: integrate the horizon band over depth strata, blending with the
    background by the plane's coverage, as the OpenCL render of band-limited shaders
    does (kernels/glsl/coverage.glsl); needs ``sigma="analytic"``.  ``version`` "300 es"
    gives the same shader for WebGL2 (clbl.export.viewer).  Uniforms take clbl's values.
    ``offsets``: the pixel is the mean of the shader at these offsets from its centre (in
    pixels; a supersampler, for bench/gl_cost.py), each with the analytic footprint."""
    root = fold_uniforms(root)
    scene = header.glsl() + "\n" + _kernel_file("scene.glsl")
    if sigma == "analytic":
        sig = ("vec2 sigma = clbl_footprint_y(p, CLBL_SIGMA_PX, ky);\n"
               "    float sigma_st = clbl_footprint_cross_y(p, CLBL_SIGMA_PX, ky);")
    elif sigma == "derivatives":
        if coverage:
            raise ValueError("horizon coverage needs sigma='analytic' (derivatives of uv "
                             "are undefined inside the strata loop)")
        sig = "\n    ".join(footprint_statements("uv"))
    else:
        raise ValueError(f"sigma must be 'analytic' or 'derivatives', not {sigma!r}")
    args = ", ".join(_INPUTS[i] for i in ["uv", "sigma"] + [
        i for i in inputs_of(root) if i not in ("uv", "sigma")])
    value = f"shade_bl({args})"
    color = f"vec3({value})" if T.size(root.ty) == 1 else f"{value}"
    extra = _kernel_file("coverage.glsl") if coverage else ""
    if offsets is not None:
        if coverage or sigma != "analytic":
            raise ValueError("a supersampled fragment shader takes the analytic footprint and "
                             "no coverage")
        table = ", ".join(f"vec2({x!r}, {y!r})" for x, y in offsets)
        body = (f"    const vec2 clbl_offsets[{len(offsets)}] = vec2[]({table});\n"
                f"    vec3 color = vec3(0.0);\n"
                f"    for (int i = 0; i < {len(offsets)}; ++i) {{\n"
                f"        bool hit;\n"
                f"        color += clbl_sample(p + clbl_offsets[i], 1.0, hit);\n"
                f"    }}\n"
                f"    color *= {1.0 / len(offsets)!r};\n")
    else:
        body = "    bool hit;\n    vec3 color = clbl_sample(p, 1.0, hit);\n" + (
            _COVERAGE_MAIN if coverage else "")
    precision = "precision highp float;\nprecision highp int;\n" if version.endswith("es") else ""
    return f"""#version {version}
{precision}out vec4 frag_color;
uniform float clbl_sigma_px;
#define CLBL_SIGMA_PX clbl_sigma_px
{scene}
{library(root, needs=["clbl_erfc"] if coverage else [])}
{extra}
vec3 clbl_sample(vec2 p, float ky, out bool hit)
{{
    vec2 uv;
    vec3 position, normal;
    hit = clbl_scene(p, uv, position, normal);
    {sig}
    return hit ? {color} : vec3(0.0);
}}

void main()
{{
    vec2 p = vec2(gl_FragCoord.x, clbl_cam[CLBL_CAM_H] - gl_FragCoord.y);  // clbl pixels: y down
{body}
    frag_color = vec4(color, 1.0);  // the background is black
}}
"""


_COVERAGE_MAIN = """    float u = clbl_horizon_depth(p.y, CLBL_SIGMA_PX);
    if (clbl_in_band(u)) {
        color = vec3(0.0);
        for (int k = 0; k < CLBL_STRATA; ++k) {
            float yk, sdk;
            float m = clbl_stratum(u, CLBL_SIGMA_PX, k, yk, sdk);
            vec3 ck = clbl_sample(vec2(p.x, yk), sdk, hit);
            color += hit ? m * ck : vec3(0.0);
        }
    }"""


class GLRenderer:
    """One EGL context; renders a shader on views into float framebuffers."""

    def __init__(self) -> None:
        import moderngl

        self.moderngl = moderngl
        self.ctx = moderngl.create_standalone_context(
            backend="egl")  # type: ignore[arg-type]  # the stubs type each setting as a dict

    def render(self, root: N.Expr, views, sigma: str = "analytic", sigma_px: float = 0.5,
               coverage: bool = False, offsets=None):
        """Images (V, H, W, C) like ShaderProgram.render_1spp (``offsets``: the mean of the
        shader at these offsets from each pixel's centre, fragment_source)."""
        prog = self.ctx.program(vertex_shader=_VERTEX, fragment_shader=fragment_source(
            root, sigma, coverage, offsets=offsets))
        tri = self.ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
        vao = self.ctx.vertex_array(prog, [(tri, "2f", "in_pos")])
        w, h = views[0].width, views[0].height
        fbo = self.ctx.framebuffer(color_attachments=[self.ctx.texture((w, h), 4, dtype="f4")])
        fbo.use()
        if "clbl_sigma_px" in prog:
            cast("moderngl.Uniform", prog["clbl_sigma_px"]).value = sigma_px
        images = []
        for view in views:
            # the driver trims the array to the elements used
            cam = cast("moderngl.Uniform", prog["clbl_cam"])
            cam.write(camera_params(view.camera, w, h)[: cam.array_length].tobytes())
            fbo.clear(0.0, 0.0, 0.0, 1.0)
            vao.render(self.moderngl.TRIANGLES)
            data = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32)
            img = data.reshape(h, w, 4)[::-1]  # GL rows are bottom-up
            images.append(img[..., :T.size(root.ty)])
        for obj in (fbo, vao, tri, prog):
            obj.release()
        return np.stack(images)
