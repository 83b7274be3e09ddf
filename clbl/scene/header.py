"""The scene's constants as each target spells them, generated from their one declaration:
the camera's slots (camera.CAMERA_LAYOUT), the geometry codes (camera.GEOMETRIES), the
sampling modes (sampling.MODES) and the horizon's depth strata (declared here).  ``clbl/kernels/scene.cl``, ``glsl/scene.glsl``,
``glsl/coverage.glsl`` and ``clbl/export/viewer.js`` read them by name; the programs that
include those files put :func:`opencl` or :func:`glsl` before them, and the viewer gets
:func:`javascript`'s table."""

from __future__ import annotations

from clbl.scene.camera import CAMERA_PARAMS_LEN, CAMERA_SLOTS, GEOMETRIES
from clbl.scene.sampling import MODES

#: the horizon band's depth strata (scene.cl's clbl_stratum explains them): bounds on the
#: row's depth into the plane in filter widths, the last standing for infinity; rows deeper
#: than BAND_BELOW filter widths are one sample, rows more than BAND_ABOVE widths above the
#: horizon background
STRATUM_BOUNDS = (0.0, 0.125, 0.25, 0.5, 1.0, 2.0, 40.0)
BAND_BELOW, BAND_ABOVE = 3.0, 4.5


def _defines(real: str) -> list[str]:
    lines = [f"#define CLBL_CAM_STRIDE {CAMERA_PARAMS_LEN}"]
    lines += [f"#define CLBL_CAM_{name} {first}" for name, first in CAMERA_SLOTS.items()]
    lines += [f"#define CLBL_GEO_{name.upper()} {code}" for code, name in enumerate(GEOMETRIES)]
    lines += [f"#define CLBL_SS_{name.upper()} {code}" for name, code in MODES.items()]
    lines += [f"#define CLBL_STRATA {len(STRATUM_BOUNDS) - 1}",
              f"#define CLBL_BAND_BELOW {real.format(BAND_BELOW)}",
              f"#define CLBL_BAND_ABOVE {real.format(BAND_ABOVE)}"]
    return lines


def opencl() -> str:
    """The scene's constants for OpenCL C (before scene.cl)."""
    bounds = ", ".join(f"{b!r}f" for b in STRATUM_BOUNDS)
    return "\n".join(["/* the scene's constants: clbl/scene/header.py */", *_defines("{!r}f"),
                      f"__constant float CLBL_STRATUM_BOUNDS[CLBL_STRATA + 1] = {{{bounds}}};"])


def glsl() -> str:
    """The scene's constants for GLSL (before glsl/scene.glsl and glsl/coverage.glsl)."""
    bounds = ", ".join(f"{b!r}" for b in STRATUM_BOUNDS)
    return "\n".join(["/* the scene's constants: clbl/scene/header.py */", *_defines("{!r}"),
                      "const float CLBL_STRATUM_BOUNDS[CLBL_STRATA + 1] = "
                      f"float[]({bounds});"])


def javascript() -> dict:
    """The constants the viewer's camera packing reads (CLBL_VIEWER.scene)."""
    return {"stride": CAMERA_PARAMS_LEN, "slots": dict(CAMERA_SLOTS),
            "geometries": list(GEOMETRIES)}
