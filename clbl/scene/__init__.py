"""Scene: the textured ground plane (or a sphere or hyperboloid) under a pinhole camera, named views, sample patterns.

Numpy reference implementations live here; ``clbl/kernels/scene.cl`` mirrors them
on OpenCL lanes (``SCENE_CL`` is its path).
"""

from pathlib import Path

from .camera import (
    CAMERA_PARAMS_LEN,
    FOOTPRINT_CONVENTIONS,
    GEOMETRIES,
    Camera,
    camera_basis,
    camera_params,
    footprint,
    footprint_cross,
    jacobian,
    pixel_centers,
    scene_inputs,
)
from .sampling import (
    MODES,
    SEEDS,
    gauss_offset,
    host_offsets,
    hash_u32,
    pixel_sample_offsets,
    pixel_shifts,
    sample_pattern,
    shifted_pattern,
)
from .views import VIEW_SETS, UnknownViewSetError, View, quadric_fits, view_set, with_scene

SCENE_CL = Path(__file__).resolve().parent.parent / "kernels" / "scene.cl"

__all__ = [
    "CAMERA_PARAMS_LEN", "FOOTPRINT_CONVENTIONS", "GEOMETRIES", "Camera", "camera_basis", "camera_params",
    "footprint", "footprint_cross", "jacobian", "pixel_centers", "scene_inputs",
    "MODES", "SEEDS", "gauss_offset", "host_offsets", "hash_u32", "pixel_sample_offsets", "pixel_shifts",
    "sample_pattern", "shifted_pattern",
    "VIEW_SETS", "UnknownViewSetError", "View", "quadric_fits", "view_set", "with_scene",
    "SCENE_CL",
]
