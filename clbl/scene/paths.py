"""Camera paths: the frames of a slow camera motion over the plane, for temporal evaluation.

Aliasing that a still hides shows in motion: a pattern finer than the pixels crawls, flickers and
forms moving moiré as the camera moves by a fraction of a pixel per frame.  Each path starts at
the paper's first view (``Camera()``) and moves it a little per frame:

- ``dolly``: forward over the plane, towards the horizon, 0.02 plane units a frame (the texture
  seen at the bottom of the image moves about a pixel a frame at 256 pixels);
- ``rotate``: a yaw of 0.5° a frame (clbl rotates the texture about the plane normal, the same
  picture);
- ``pan``: sideways, 0.013 plane units a frame;
- ``time``: the camera still and the scene's time advancing 1/30 s a frame, from the start
  view's (clbl.scene.inputs.DEFAULT_TIME): a time-driven pattern moves as its author made it.

The camera itself never leaves (0, 0, height): moving over the plane is an offset of the texture
coordinates, uv = scale·Rot·(P.xy + d) + offset, the same picture as moving the camera by d.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .camera import Camera, _to_uv
from .views import View

#: per-frame motion of each path: (forward, sideways) plane units, yaw in degrees, seconds
PATHS = {"dolly": (0.02, 0.0, 0.0, 0.0), "rotate": (0.0, 0.0, 0.5, 0.0),
         "pan": (0.0, 0.013, 0.0, 0.0), "time": (0.0, 0.0, 0.0, 1.0 / 30.0)}


def camera_path(name: str, frames: int, start: Camera = Camera()) -> tuple[Camera, ...]:
    """The ``frames`` cameras of path ``name`` from ``start``."""
    if name not in PATHS:
        raise ValueError(f"unknown camera path {name!r}; known: {', '.join(PATHS)}")
    if frames < 2:
        raise ValueError(f"a camera path needs at least 2 frames, got {frames}")
    forward, sideways, yaw, seconds = PATHS[name]
    out = []
    for k in range(frames):
        moved = dataclasses.replace(start, rotation_deg=start.rotation_deg + yaw * k,
                                    time=start.time + seconds * k)
        # the offset that shows the plane as seen from a camera moved by d over it
        shift = _to_uv(moved, np.array([[sideways * k, forward * k]]))[0]  # linear in d
        sx, sy = (float(v) for v in np.asarray(start.offset) + shift)
        offset = (sx, sy)
        out.append(dataclasses.replace(moved, offset=offset))
    return tuple(out)


def path_views(name: str, frames: int, width: int, height: int,
               start: Camera = Camera()) -> tuple[View, ...]:
    """The frames of a path as views, named ``"<path>/<frame>"``."""
    return tuple(View(c, width, height, f"{name}/{k}")
                 for k, c in enumerate(camera_path(name, frames, start)))
