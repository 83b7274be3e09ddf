"""The GLSL twins of the band-limited primitives (``clbl/kernels/glsl/bl_*.glsl``).

Each registered primitive ``<fn>_<kernel>`` of :data:`clbl.bandlimit.primitives.PRIMITIVES` has a
GLSL function ``clbl_bl_<fn>_<kernel>(float x, float w)`` (pown: ``(float x, float w, int n)``)
in ``bl_<fn>.glsl``, which mirrors its OpenCL twin ``bl_<fn>.cl`` and needs only
``bl_common.glsl`` before it (that file also defines ``clbl_erf`` / ``clbl_erfc``, which GLSL
lacks).  The files carry no ``#version`` line and compile as ``#version 330 core`` and as
``#version 300 es`` (with ``precision highp float; precision highp int;``), so the exporter
prepends its own header and includes only the files a shader uses.
"""

from __future__ import annotations

from pathlib import Path

from clbl.bandlimit.primitives import PRIMITIVES, Primitive

#: Folder holding bl_common.glsl and the bl_<fn>.glsl files.
GLSL_DIR = Path(__file__).resolve().parent.parent / "kernels" / "glsl"
COMMON_GLSL = "bl_common.glsl"


def _prim(p: str | Primitive) -> Primitive:
    if isinstance(p, Primitive):
        return p
    from clbl.bandlimit.noise import NOISE_PRIMITIVES

    try:
        return PRIMITIVES[p] if p in PRIMITIVES else NOISE_PRIMITIVES[p]
    except KeyError:
        raise ValueError(f"no band-limited primitive {p!r}; known: {', '.join(PRIMITIVES)}") from None


def glsl_name(prim_name: str | Primitive) -> str:
    """The GLSL function of a primitive: ``"fract_box"`` → ``"clbl_bl_fract_box"``
    (noise primitives: one function for every kernel, ``clbl_bl_gabor``, in noise.glsl)."""
    p = _prim(prim_name)
    return p.cl_name if p.vector_args else f"clbl_bl_{p.name}"


def glsl_file(prim_name: str | Primitive) -> str:
    """The file defining a primitive's GLSL function: ``"fract_box"`` → ``"bl_fract.glsl"``."""
    return f"bl_{_prim(prim_name).fn}.glsl"


def glsl_files(prim_names) -> list[str]:
    """The .glsl files defining ``prim_names`` (names or Primitives), bl_common.glsl first, each once."""
    files = [COMMON_GLSL]
    for p in prim_names:
        f = glsl_file(p)
        if f not in files:
            files.append(f)
    return files


def glsl_source(prim_names) -> str:
    """The GLSL text of the primitive library needed by ``prim_names`` (no #version line)."""
    return "\n".join((GLSL_DIR / f).read_text() for f in glsl_files(prim_names))
