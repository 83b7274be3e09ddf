"""The scene inputs, declared once: what a shader's entry function may take, each input's type,
and its slot in the per-lane input array the OpenCL harness fills (render.cl's ``in[]``,
``CLBL_IN_<NAME>`` in the generated source).  The type checker, the OpenCL and GLSL targets, the
pretty-printer, the renderer and the width models all read this table; the target expression
tables (export/gl.py, export/forms.py) are keyed by it, and a test holds every key set to it."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SceneInput:
    name: str
    ty: str
    slot: int  # first component's index in the harness's input array
    entry: bool = True  # an entry function may take it (sigma is the band-limited shader's)


#: in the canonical order of function parameters (uv and sigma first)
INPUTS = (
    SceneInput("uv", "vec2", 0),
    SceneInput("sigma", "vec2", 15, entry=False),  # the footprint (σ_s, σ_t)
    SceneInput("position", "vec3", 2),
    SceneInput("normal", "vec3", 5),
    SceneInput("light_dir", "vec3", 8),
    SceneInput("view_dir", "vec3", 11),
    SceneInput("time", "float", 14),
)
_SIZE = {"float": 1, "vec2": 2, "vec3": 3}
#: name → type of every input, in the canonical order
TYPES = {i.name: i.ty for i in INPUTS}
#: name → type of the inputs an entry function may take
ENTRY_TYPES = {i.name: i.ty for i in INPUTS if i.entry}
#: name → first slot in the harness's input array
SLOTS = {i.name: i.slot for i in INPUTS}
#: floats in the harness's input array
SLOT_COUNT = max(i.slot + _SIZE[i.ty] for i in INPUTS)


def size(name: str) -> int:
    """Components of input ``name``."""
    return _SIZE[TYPES[name]]


def defines() -> list[str]:
    """The slots as OpenCL ``#define``s (render.cl reads them)."""
    return [f"#define CLBL_NIN {SLOT_COUNT}"] + [
        f"#define CLBL_IN_{i.name.upper()} {i.slot}" for i in INPUTS]
