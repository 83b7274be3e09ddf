"""Headless OpenGL rendering of exported shaders (moderngl on Mesa through EGL),
on clbl's scene, to compare with the OpenCL render of the same shader.

``sigma="analytic"`` passes clbl's analytic footprint (kernels/glsl/scene.glsl);
``sigma="derivatives"`` derives it from dFdx/dFdy of uv as the exported
fragment shaders do.
"""

from __future__ import annotations

from importlib import resources

import numpy as np

from clbl.codegen.glsl import inputs_of, library
from clbl.ir import nodes as N
from clbl.lang import types as T
from clbl.scene import camera_params

_VERTEX = """#version 330 core
in vec2 in_pos;
void main() { gl_Position = vec4(in_pos, 0.0, 1.0); }
"""

_INPUTS = {"uv": "uv", "sigma": "sigma", "position": "position",
           "normal": "vec3(0.0, 0.0, 1.0)", "view_dir": "normalize(-clbl_ray(p))",
           "light_dir": "vec3(clbl_cam[20], clbl_cam[21], clbl_cam[22])", "time": "clbl_cam[23]"}


def fragment_source(root: N.Expr, sigma: str) -> str:
    scene = resources.files("clbl.kernels").joinpath("glsl/scene.glsl").read_text()
    if sigma == "analytic":
        sig = "vec2 sigma = clbl_footprint(p, CLBL_SIGMA_PX);"
    elif sigma == "derivatives":
        sig = ("vec2 dx = dFdx(uv), dy = dFdy(uv);\n"
               "    vec2 sigma = CLBL_SIGMA_PX * sqrt(dx * dx + dy * dy);")
    else:
        raise ValueError(f"sigma must be 'analytic' or 'derivatives', not {sigma!r}")
    args = ", ".join(_INPUTS[i] for i in ["uv", "sigma"] + [
        i for i in inputs_of(root) if i not in ("uv", "sigma")])
    value = f"shade_bl({args})"
    color = f"vec4(vec3({value}), 1.0)" if T.size(root.ty) == 1 else f"vec4({value}, 1.0)"
    return f"""#version 330 core
out vec4 frag_color;
uniform float clbl_sigma_px;
#define CLBL_SIGMA_PX clbl_sigma_px
{scene}
{library(root)}
void main()
{{
    vec2 p = vec2(gl_FragCoord.x, clbl_cam[14] - gl_FragCoord.y);  // clbl pixels: y down
    vec2 uv;
    vec3 position;
    bool hit = clbl_scene(p, uv, position);
    {sig}
    frag_color = hit ? {color} : vec4(0.0, 0.0, 0.0, 1.0);
}}
"""


class GLRenderer:
    """One EGL context; renders a shader on views into float framebuffers."""

    def __init__(self):
        import moderngl

        self.moderngl = moderngl
        self.ctx = moderngl.create_standalone_context(backend="egl")

    def render(self, root: N.Expr, views, sigma: str = "analytic", sigma_px: float = 0.5):
        """Images (V, H, W, C) like ShaderProgram.render_1spp."""
        prog = self.ctx.program(vertex_shader=_VERTEX,
                                fragment_shader=fragment_source(root, sigma))
        tri = self.ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
        vao = self.ctx.vertex_array(prog, [(tri, "2f", "in_pos")])
        w, h = views[0].width, views[0].height
        fbo = self.ctx.framebuffer(color_attachments=[self.ctx.texture((w, h), 4, dtype="f4")])
        fbo.use()
        if "clbl_sigma_px" in prog:
            prog["clbl_sigma_px"].value = sigma_px
        images = []
        for view in views:
            cam = prog["clbl_cam"]  # the driver trims the array to the elements used
            cam.write(camera_params(view.camera, w, h)[: cam.array_length].tobytes())
            fbo.clear(0.0, 0.0, 0.0, 1.0)
            vao.render(self.moderngl.TRIANGLES)
            data = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32)
            img = data.reshape(h, w, 4)[::-1]  # GL rows are bottom-up
            images.append(img[..., :T.size(root.ty)])
        for obj in (fbo, vao, tri, prog):
            obj.release()
        return np.stack(images)
