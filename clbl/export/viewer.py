"""A live side-by-side viewer: one HTML page rendering the original shader (one sample per
pixel) and the band-limited one on clbl's plane (or sphere or hyperboloid, docs/geometry.md) in
WebGL2, with the camera under the mouse.

Both halves are the fragment shaders :func:`clbl.export.gl.fragment_source` prints for OpenGL,
at ``#version 300 es``: clbl's scene (kernels/glsl/scene.glsl) and its analytic footprint, so a
still of the page matches the OpenCL render of the same view (tests/test_viewer.py checks it in
headless Chromium).  The band-limited half leaves out the horizon coverage (as the exported
fragment shaders do): integrating the horizon band runs the whole shader per depth stratum,
and SwiftShader took minutes to compile that for wood.  The page's script (viewer.js) packs the
camera as clbl.scene.camera_params does.
"""

from __future__ import annotations

import dataclasses
import html
import json
from importlib import resources

from clbl.export.gl import fragment_source
from clbl.ir import nodes as N
from clbl.scene import GEOMETRIES, Camera, header
from clbl.scene.camera import CAMERA_LIMITS, GRAZING_DEG

SIGMA_PX = 0.5
CANVAS_GAP = 8  # pixels between the two canvases


def viewer_html(original: N.Expr, bandlimited: N.Expr, title: str, camera: Camera = Camera(),
                width: int = 384, height: int = 384, coverage: bool = False) -> str:
    """The page: two ``width`` x ``height`` canvases at the top left (the original, then the
    band-limited shader), the camera's state and a status line under them."""
    programs = [
        {"canvas": "original", "label": "original, 1 sample per pixel",
         "fragment": fragment_source(original, "analytic", False, "300 es")},
        {"canvas": "bandlimited", "label": "band-limited by clbl",
         "fragment": fragment_source(bandlimited, "analytic", coverage, "300 es")},
    ]
    config = {"camera": dataclasses.asdict(camera), "sigma_px": SIGMA_PX, "programs": programs,
              "geometries": list(GEOMETRIES), "grazing_deg": GRAZING_DEG,
              "limits": CAMERA_LIMITS, "scene": header.javascript()}
    script = resources.files("clbl.export").joinpath("viewer.js").read_text()
    data = json.dumps(config).replace("</", "<\\/")  # no "</script>" inside the script
    canvases = "".join(
        f'<figure><canvas id="{p["canvas"]}" width="{width}" height="{height}"></canvas>'
        f'<figcaption>{html.escape(p["label"])}</figcaption></figure>' for p in programs)
    choices = "".join(f'<option value="{g}">{g}</option>' for g in GEOMETRIES)
    return f"""<!doctype html>
<meta charset="utf-8">
<title>{html.escape(title)}</title>
<style>
body {{ margin: 0; font: 13px/1.4 system-ui, sans-serif; color: #222; }}
figure {{ display: inline-block; width: {width}px; margin: 0 {CANVAS_GAP}px 0 0;
          vertical-align: top; }}
canvas {{ display: block; cursor: grab; touch-action: none; }}
p {{ margin: 4px 8px; }}
</style>
<div>{canvases}</div>
<p>{html.escape(title)}: drag to turn and tilt, scroll to move over the surface, shift+scroll to
rise or sink; surface <select id="geometry">{choices}</select>. <span id="camera"></span></p>
<p>status: <span id="status">loading</span></p>
<script>const CLBL_VIEWER = {data};</script>
<script>{script}</script>
"""
