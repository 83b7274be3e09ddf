"""Named sets of views: the paper's training rotations and held-out cameras.

``"paper"`` follows Dorn et al. (docs/method.md section 6): the default camera with the
texture rotated about the plane normal five times. ``"heldout"`` holds cameras
that differ in height, pitch, field of view, rotation, offset and scale; the
search never fits on them, so their error measures generalization.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .camera import Camera

PAPER_ROTATIONS_DEG = (0.0, 17.0, 34.0, 51.0, 68.0)

VIEW_SETS: dict[str, tuple[Camera, ...]] = {
    "paper": tuple(Camera(rotation_deg=r) for r in PAPER_ROTATIONS_DEG),
    # Rotations and offsets deliberately avoid the paper's values and multiples of them.
    "heldout": (
        Camera(height=1.5, pitch_deg=15.0, rotation_deg=8.5, offset=(0.37, 1.91)),
        Camera(height=0.6, pitch_deg=20.0, fov_deg=50.0, rotation_deg=41.0, offset=(-2.3, 0.7)),
        Camera(height=1.2, pitch_deg=10.0, fov_deg=70.0, rotation_deg=77.0, texture_scale=3.0),
        Camera(height=0.8, pitch_deg=28.0, fov_deg=65.0, rotation_deg=123.0, offset=(5.1, -3.3)),
    ),
}


class UnknownViewSetError(KeyError):
    """A view-set name that is not in :data:`VIEW_SETS`."""

    def __str__(self) -> str:  # KeyError would repr() the message, quotes and all
        return str(self.args[0])


@dataclass(frozen=True)
class View:
    """One camera rendered at one image size."""

    camera: Camera
    width: int = 256
    height: int = 256
    name: str = ""

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ValueError(f"View size must be positive, got {self.width}x{self.height}")


def view_set(name: str, width: int = 256, height: int = 256) -> tuple[View, ...]:
    """The named views at the given image size, named ``"<set>/<index>"``."""
    try:
        cameras = VIEW_SETS[name]
    except KeyError:
        raise UnknownViewSetError(
            f"unknown view set {name!r}; known: {', '.join(sorted(VIEW_SETS))}"
        ) from None
    return tuple(View(cam, width, height, f"{name}/{i}") for i, cam in enumerate(cameras))


def with_scene(views, geometry: str | None = None, texture_scale: float | None = None) -> list[View]:
    """``views`` with every camera moved onto ``geometry`` and its texture scaled by
    ``texture_scale`` (each left as it is where None): how an experiment's ``scene`` section
    applies to a named view set."""
    changes = {k: v for k, v in (("geometry", geometry), ("texture_scale", texture_scale))
               if v is not None}
    return [replace(v, camera=replace(v.camera, **changes)) if changes else v for v in views]


def quadric_fits(view: View) -> str | None:
    """Why ``view``'s quadric cannot fill its frame (a field of view too wide), or None."""
    if view.camera.geometry == "plane":
        return None
    from .camera import quadric

    try:
        quadric(view.camera, view.width, view.height)
    except ValueError as exc:
        return f"view {view.name or '?'}: {exc}"
    return None
