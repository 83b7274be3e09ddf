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
    pixel: bool = True  # differs from pixel to pixel (light_dir and time are the frame's)


#: in the canonical order of function parameters (uv and sigma first)
INPUTS = (
    SceneInput("uv", "vec2", 0),
    SceneInput("sigma", "vec2", 15, entry=False),  # the footprint (σ_s, σ_t)
    # its covariance's cross term Σ_st: Σ = [[σ_s², Σ_st], [Σ_st, σ_t²]] = σ_px² J Jᵀ
    SceneInput("sigma_st", "float", 17, entry=False),
    SceneInput("position", "vec3", 2),
    SceneInput("normal", "vec3", 5),
    SceneInput("light_dir", "vec3", 8, pixel=False),
    SceneInput("view_dir", "vec3", 11),
    SceneInput("time", "float", 14, pixel=False),
)
_SIZE = {"float": 1, "vec2": 2, "vec3": 3}
#: name → type of every input, in the canonical order
TYPES = {i.name: i.ty for i in INPUTS}
#: name → type of the inputs an entry function may take
ENTRY_TYPES = {i.name: i.ty for i in INPUTS if i.entry}
#: name → first slot in the harness's input array
SLOTS = {i.name: i.slot for i in INPUTS}
#: the inputs that differ from pixel to pixel: a node that reads none of them cannot alias
PER_PIXEL = frozenset(i.name for i in INPUTS if i.pixel)
#: floats in the harness's input array
SLOT_COUNT = max(i.slot + _SIZE[i.ty] for i in INPUTS)
# the scene's footprint function writes (σ_s, σ_t, Σ_st) as three adjacent slots (render.cl)
assert SLOTS["sigma_st"] == SLOTS["sigma"] + 2


#: the scene's time when nothing sets it, in seconds (Camera.time): at 0 a time-driven pattern
#: is often degenerate (sin(time) is 0: a plasma all black, waves without their wave)
DEFAULT_TIME = 2.0
#: the canvas a pixel-coordinate shader is drawn on (Shadertoy's fragCoord, gl_FragCoord),
#: in pixels, and the texture-coordinate units of clbl's surfaces it covers: fragCoord =
#: (uv / span) · canvas, and Godot's UV and three.js's vUv are uv / span (docs/conventions.md).
#: Square, so that round stays round; 8 units (2 units of the plane at the views' texture
#: scale of 4) is about the width the paper views show of the plane in their nearest rows, so
#: the pattern shows there near the scale its author drew it at, and smaller towards the
#: horizon (at 1 unit a canvas, 6 cells of one were less than a pixel even there)
DEFAULT_CANVAS = (512, 512)
DEFAULT_CANVAS_SPAN = 8.0


@dataclass(frozen=True)
class FrameInput:
    """A value the same for every pixel of a frame, which shader conventions bind their
    uniforms to (Shadertoy's ``iMouse``, The Book of Shaders' ``u_resolution``, Godot's
    ``TIME``).  ``time`` is each view's (the camera's); the others are the same in every view
    of a run, ``default`` unless a uniform's value is given (``resolution``: the canvas)."""

    name: str
    ty: str
    default: tuple | None
    doc: str


FRAME_INPUTS = {i.name: i for i in (
    FrameInput("time", "float", None, f"seconds: each view's time (default {DEFAULT_TIME})"),
    FrameInput("resolution", "vec3", None, "the canvas, (width, height, 1) pixels"),
    FrameInput("mouse", "vec4", (0.0, 0.0, 0.0, 0.0),
               "the mouse: position and click position in canvas pixels (not moved: 0)"),
    FrameInput("time_delta", "float", (1.0 / 60.0,), "seconds per frame (60 frames a second)"),
    FrameInput("frame", "int", (round(DEFAULT_TIME * 60),), "frame number (time · 60)"),
    FrameInput("frame_rate", "float", (60.0,), "frames per second"),
    FrameInput("date", "vec4", (2026.0, 0.0, 1.0, 43200.0 + DEFAULT_TIME),
               "year, month (0-11), day, seconds since midnight: 1 January 2026, noon"),
)}


def frame_value(name: str, canvas: tuple[int, int] = DEFAULT_CANVAS) -> tuple:
    """The components of frame input ``name`` (not ``time``: each view has its own)."""
    if name == "resolution":
        return (float(canvas[0]), float(canvas[1]), 1.0)
    default = FRAME_INPUTS[name].default
    if default is None:
        raise ValueError(f"frame input {name!r} has a value per view, not one per run")
    return default


def size(name: str) -> int:
    """Components of input ``name``."""
    return _SIZE[TYPES[name]]


def defines() -> list[str]:
    """The slots as OpenCL ``#define``s (render.cl reads them)."""
    return [f"#define CLBL_NIN {SLOT_COUNT}"] + [
        f"#define CLBL_IN_{i.name.upper()} {i.slot}" for i in INPUTS]
