"""OpenCL against OpenGL renders of the exported band-limited shaders.

    python bench/export.py [--size 256] [--json PATH]

For every example shader and kernel (every candidate replaced, dataflow widths):
RMSE between the OpenCL render and the headless OpenGL render (moderngl, Mesa
llvmpipe via EGL) of the exported GLSL, with sigma passed from clbl's analytic
footprint and with sigma derived from dFdx/dFdy as the exported fragment shaders
do; and each one's RMSE against the 2048-spp ground truth.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from clbl.bandlimit.transform import bandlimit
from clbl.export.gl import GLRenderer
from clbl.metrics import rmse
from clbl.render import ShaderProgram
from clbl.scene import SEEDS, view_set
from clbl.shader import load

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--json", type=Path, default=ROOT / "out/bench/export.json")
    args = ap.parse_args(argv)
    views = list(view_set("paper", args.size, args.size))
    gl = GLRenderer()
    rows = []
    print("| shader | kernel | CL vs GL (analytic σ) | CL vs GL (dFdx/dFdy σ) | bl RMSE (CL) "
          "| bl RMSE (GL, dFdx/dFdy) |\n|---|---|---|---|---|---|")
    for path in sorted((ROOT / "shaders").glob("*.glsl")):
        shader = load(path)
        truth = ShaderProgram(shader.root).render_ss(views, 2048, SEEDS["ground_truth"])
        for kernel in ("gauss", "box", "tent"):
            root = bandlimit(shader.root, "all", kernel).root
            cl_img = ShaderProgram(root).render_1spp(views)
            analytic = gl.render(root, views, "analytic")
            derived = gl.render(root, views, "derivatives")
            row = {"shader": path.stem, "kernel": kernel,
                   "cl_vs_gl_analytic": rmse(analytic, cl_img),
                   "cl_vs_gl_derivatives": rmse(derived, cl_img),
                   "bl_cl": rmse(cl_img, truth), "bl_gl_derivatives": rmse(derived, truth)}
            rows.append(row)
            print(f"| {row['shader']} | {kernel} | {row['cl_vs_gl_analytic']:.2e} | "
                  f"{row['cl_vs_gl_derivatives']:.4f} | {row['bl_cl']:.4f} | "
                  f"{row['bl_gl_derivatives']:.4f} |")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"size": args.size, "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
