"""Pinhole camera over a surface (the ground plane z = 0, a sphere or a hyperboloid), and
per-pixel shading inputs.

This is the numpy reference of the scene; ``clbl/kernels/scene.cl`` mirrors it on
OpenCL lanes from the float array that :func:`camera_params` packs.

Conventions (docs/method.md sections 2 and 6):

- Image W x H, continuous pixel coordinates x right, y down; pixel (i, j) has
  its centre at (i + 0.5, j + 0.5).
- The camera sits at C = (0, 0, height) looking along +y, tilted down by
  ``pitch_deg``. Its basis is F (forward), R = (1, 0, 0) (right) and U (up).
  The ray through (x, y) is D = F + a R + b U with a = (x - W/2) k,
  b = (H/2 - y) k, k = 2 tan(fov/2) / H.
- A ray hits the plane iff D.z < 0, at t = -height / D.z, P = C + t D.
- Texture coordinates: uv = texture_scale * Rot(rotation) * P.xy + offset.
  Rotating the texture about the plane normal is the same picture as yawing
  the camera, so the camera itself never yaws.

The Jacobian d(s,t)/d(x,y) is analytic: dD/dx = k R and dD/dy = -k U give
dt/dx = height * dD.z/dx / D.z**2 and dP/dx = dt/dx * D + t * dD/dx (same for y).

Curved surfaces (``geometry``, docs/geometry.md) are quadrics q(P') = P'ᵀ M P' = r² about a
centre on the view axis, P' = P - centre, with M = I (sphere) or diag(-1, 1, 1) (a hyperboloid
of one sheet about the camera's right axis).  ``height`` is then the distance from the camera to
the surface along the view axis, and the radius is chosen so that the surface fills the frame
and meets the frame's outermost ray at GRAZING_DEG incidence: no silhouette is in view, so the
comparison is of shading alone.  The ray hits at the near root of the quadratic, and the
implicit function theorem gives the Jacobian: ∇q·(dt D + t dD) = 0, so dt = -t ∇q·dD / ∇q·D.
Texture coordinates are the surface's chart (u0, v0) in arc length at the radius: latitude and
longitude about the camera's right axis on the sphere, position along that axis and angle about
it on the hyperboloid (so the point facing the camera is (0, 0) and the seam and poles are out
of view); the plane's chart is P.xy.  Texture scale, rotation and offset then act on (u0, v0) alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clbl.scene.inputs import DEFAULT_TIME

#: The float array :func:`camera_params` packs, declared once: (slot name, floats) in order.
#: The OpenCL and GLSL scenes and the viewer's JavaScript read it by name (``CLBL_CAM_<NAME>``,
#: written by clbl.scene.header); no slot is a bare number anywhere else.
CAMERA_LAYOUT = (("POS", 3), ("F", 3), ("R", 3), ("U", 3), ("K", 1), ("W", 1), ("H", 1),
                 ("SCALE", 1), ("COS", 1), ("SIN", 1), ("OFFSET", 2), ("LIGHT", 3), ("TIME", 1),
                 ("HORIZON", 1), ("DZDY", 1), ("GEOMETRY", 1), ("RADIUS", 1), ("C0", 1),
                 ("CENTRE", 3))
#: slot name → its first index in :func:`camera_params`
CAMERA_SLOTS = {name: sum(n for _, n in CAMERA_LAYOUT[:i])
                for i, (name, _) in enumerate(CAMERA_LAYOUT)}
#: Length of the float array from :func:`camera_params` (the slots, padded to 32 floats).
CAMERA_PARAMS_LEN = 32
assert sum(n for _, n in CAMERA_LAYOUT) <= CAMERA_PARAMS_LEN
CAM_POS, CAM_F, CAM_R, CAM_U = (CAMERA_SLOTS[k] for k in ("POS", "F", "R", "U"))
CAM_K, CAM_W, CAM_H, CAM_SCALE, CAM_COS, CAM_SIN = (
    CAMERA_SLOTS[k] for k in ("K", "W", "H", "SCALE", "COS", "SIN"))
CAM_OFFSET, CAM_LIGHT, CAM_TIME, CAM_HORIZON, CAM_DZDY = (
    CAMERA_SLOTS[k] for k in ("OFFSET", "LIGHT", "TIME", "HORIZON", "DZDY"))
CAM_GEOMETRY, CAM_RADIUS, CAM_C0, CAM_CENTRE = (
    CAMERA_SLOTS[k] for k in ("GEOMETRY", "RADIUS", "C0", "CENTRE"))

#: the surfaces a camera can look at, by their code in ``camera_params`` (scene.cl's
#: CLBL_GEO_*): the plane, and the quadrics of Yang & Barnes 2018
GEOMETRIES = ("plane", "sphere", "hyperboloid")
#: the quadric's diagonal M (q(P') = P'ᵀ M P'); the hyperboloid's axis is x, the camera's right
#: (the camera never rolls, so R = x)
QUADRICS = {"sphere": (1.0, 1.0, 1.0), "hyperboloid": (-1.0, 1.0, 1.0)}
#: incidence angle (degrees from the normal) at which the frame's outermost ray meets a quadric
GRAZING_DEG = 80.0

FOOTPRINT_CONVENTIONS = ("diagonal", "l1")


def _finite(name: str, value: float) -> None:
    if not math.isfinite(value):
        raise ValueError(f"Camera.{name} must be finite, got {value!r}")


#: the open interval each camera setting lies in (None: unbounded); the Camera and the live
#: viewer's address (viewer.js) both hold a view to them
CAMERA_LIMITS = {"height": (0.0, None), "fov_deg": (0.0, 180.0), "pitch_deg": (-90.0, 90.0),
                 "texture_scale": (0.0, None)}


def _bound(value) -> str:
    return "inf" if value is None else f"{value:g}"


@dataclass(frozen=True)
class Camera:
    """A pinhole camera above the ground plane, plus the texture mapping and lighting."""

    height: float = 1.0
    pitch_deg: float = 25.0
    fov_deg: float = 60.0
    rotation_deg: float = 0.0
    texture_scale: float = 4.0
    offset: tuple[float, float] = (0.0, 0.0)
    light_dir: tuple[float, float, float] = (0.3, 0.4, 0.866)
    time: float = DEFAULT_TIME  # seconds (clbl.scene.inputs)
    geometry: str = "plane"

    def __post_init__(self) -> None:
        for name in ("height", "pitch_deg", "fov_deg", "rotation_deg", "texture_scale", "time"):
            _finite(name, float(getattr(self, name)))
        if self.geometry not in GEOMETRIES:
            raise ValueError(f"Camera.geometry must be one of {', '.join(GEOMETRIES)}, "
                             f"got {self.geometry!r}")
        for name, (low, high) in CAMERA_LIMITS.items():
            value = getattr(self, name)
            if not (low is None or value > low) or not (high is None or value < high):
                raise ValueError(f"Camera.{name} must be in ({_bound(low)}, {_bound(high)}), "
                                 f"got {value}")
        if self.geometry == "plane" and self.pitch_deg <= -self.fov_deg / 2:
            # Every ray would point at or above the horizon: an empty image.
            raise ValueError(
                f"Camera.pitch_deg={self.pitch_deg} with fov_deg={self.fov_deg} sees no ground;"
                " need pitch_deg > -fov_deg/2"
            )
        self._check_vector("offset", self.offset, 2)
        self._check_vector("light_dir", self.light_dir, 3)
        # Tuples of floats keep the frozen camera hashable when given lists or arrays.
        object.__setattr__(self, "offset", tuple(float(v) for v in self.offset))
        object.__setattr__(self, "light_dir", tuple(float(v) for v in self.light_dir))
        if math.hypot(*self.light_dir) == 0:
            raise ValueError("Camera.light_dir must be non-zero")

    @staticmethod
    def _check_vector(name: str, value, n: int) -> None:
        if len(value) != n or not all(math.isfinite(float(v)) for v in value):
            raise ValueError(f"Camera.{name} must be {n} finite numbers, got {value!r}")

    @property
    def horizon_visible(self) -> bool:
        """Whether the plane's horizon line lies inside the vertical field of view (quadrics
        fill the frame: they have none)."""
        return self.geometry == "plane" and abs(self.pitch_deg) < self.fov_deg / 2


def camera_basis(camera: Camera) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Camera position C and the orthonormal basis F, R, U (float64, world space)."""
    p = math.radians(camera.pitch_deg)
    c = np.array([0.0, 0.0, camera.height])
    f = np.array([0.0, math.cos(p), -math.sin(p)])
    r = np.array([1.0, 0.0, 0.0])
    u = np.array([0.0, math.sin(p), math.cos(p)])  # R x F, so up tilts with the pitch
    return c, f, r, u


def _pixel_step(camera: Camera, height: int) -> float:
    return 2.0 * math.tan(math.radians(camera.fov_deg) / 2) / height


def _light(camera: Camera) -> np.ndarray:
    light = np.asarray(camera.light_dir, dtype=np.float64)
    return light / np.linalg.norm(light)


@dataclass(frozen=True)
class Quadric:
    """The quadric a camera looks at in a ``width`` x ``height`` image (docs/geometry.md)."""

    m: np.ndarray  # diagonal of M
    radius: float
    centre: np.ndarray  # world space, on the view axis
    c0: float  # q(O) - r² for O = C - centre, the quadratic's constant term, > 0 (outside)


def frame_angle(camera: Camera, width: int, height: int) -> float:
    """Angle (radians) between the view axis and the frame ray a quadric must still catch: the
    corner ray for the sphere; for the hyperboloid, whose axis runs along the image rows, the
    top and bottom edge's."""
    k = _pixel_step(camera, height)
    reach = math.hypot(width / 2, height / 2) if camera.geometry == "sphere" else height / 2
    return math.atan(k * reach)


def quadric(camera: Camera, width: int, height: int) -> Quadric:
    """The sphere or hyperboloid of ``camera.geometry``: radius r with r / (r + height) =
    sin(frame angle) / sin(GRAZING_DEG), so the outermost ray meets it at that incidence."""
    if camera.geometry not in QUADRICS:
        raise ValueError(f"{camera.geometry!r} is not a quadric")
    alpha = frame_angle(camera, width, height)
    ratio = math.sin(alpha) / math.sin(math.radians(GRAZING_DEG))
    if ratio >= 1.0:
        raise ValueError(
            f"Camera.fov_deg={camera.fov_deg} is too wide for a {camera.geometry} to fill a "
            f"{width}x{height} frame: its outermost ray is {math.degrees(alpha):.1f}° off axis, "
            f"need < {GRAZING_DEG}°")
    r = camera.height * ratio / (1.0 - ratio)
    c, f, _, _ = camera_basis(camera)
    return Quadric(np.asarray(QUADRICS[camera.geometry]), r, c + (r + camera.height) * f,
                   camera.height * (2.0 * r + camera.height))


def _chart(camera: Camera, q: Quadric | None, p: np.ndarray):
    """Surface coordinates (u0, v0) of points p (n, 3) (world, on the surface) and their
    gradients with respect to P, each (n, 3).  The plane's chart is P.xy.  A quadric's is
    about its axis, the camera's right R: v0 is the angle ψ about R from the direction back to
    the camera (-F, towards U), so the point facing the camera is (0, 0) and the seam is
    behind; u0 is the latitude towards R on the sphere and the position along R on the
    hyperboloid.  Angles are in arc length at the radius.  The chart's singular points (the
    sphere's poles, at ±R) are 90° from the point facing the camera, past the visible cap."""
    n = len(p)
    if q is None:
        return p[:, 0], p[:, 1], np.tile([1.0, 0.0, 0.0], (n, 1)), np.tile([0.0, 1.0, 0.0], (n, 1))
    _, f, _, u = camera_basis(camera)
    local = p - q.centre
    x = local[:, 0]
    a, b = local @ u, -(local @ f)  # (R = x: the axis; U and -F span the plane across it)
    rho2 = np.maximum(a * a + b * b, 1e-300)
    r = q.radius
    gv = r * (b[:, None] * u + a[:, None] * f) / rho2[:, None]
    v0 = r * np.arctan2(a, b)
    if camera.geometry == "hyperboloid":
        return x, v0, np.tile([1.0, 0.0, 0.0], (n, 1)), gv
    rho = np.sqrt(rho2)
    across = local - x[:, None] * np.array([1.0, 0.0, 0.0])  # (0, y', z'): ρ's gradient times ρ
    gu = r * (rho[:, None] * np.array([1.0, 0.0, 0.0]) - (x / rho)[:, None] * across) \
        / (rho2 + x * x)[:, None]
    return r * np.arctan2(x, rho), v0, gu, gv


def pixel_centers(width: int, height: int, dtype=np.float32) -> tuple[np.ndarray, np.ndarray]:
    """Continuous coordinates of all pixel centres, flattened row-major (y outer)."""
    y, x = np.mgrid[0:height, 0:width]
    return (x.ravel() + 0.5).astype(dtype), (y.ravel() + 0.5).astype(dtype)


def _rays(camera: Camera, width: int, height: int, x, y) -> np.ndarray:
    """Unnormalized ray directions D (n, 3) in float64."""
    _, f, r, u = camera_basis(camera)
    k = _pixel_step(camera, height)
    a = (np.asarray(x, np.float64).ravel() - width / 2) * k
    b = (height / 2 - np.asarray(y, np.float64).ravel()) * k
    return f + a[:, None] * r + b[:, None] * u


def _intersect(camera: Camera, width: int, height: int, d: np.ndarray):
    """Hit mask, ray parameter t (0 for misses, so nothing downstream turns NaN), the surface
    points P (n, 3; 0 for misses) and the (unnormalized) surface gradient ∇q there."""
    c = np.array([0.0, 0.0, camera.height])
    if camera.geometry == "plane":
        hit = d[:, 2] < 0
        safe_dz = np.where(hit, d[:, 2], -1.0)
        t = np.where(hit, -camera.height / safe_dz, 0.0)
        p = c + t[:, None] * d
        p[:, 2] = 0.0  # on the plane exactly, not C.z + t D.z up to rounding
        grad = np.broadcast_to([0.0, 0.0, 1.0], d.shape)
    else:
        q = quadric(camera, width, height)
        o = c - q.centre
        a = np.einsum("ij,j,ij->i", d, q.m, d)
        b = d @ (q.m * o)
        disc = b * b - a * q.c0
        s = np.sqrt(np.maximum(disc, 0.0))
        den = s - b  # near root t = c0 / (s - b): the stable form, valid for any sign of a
        hit = (disc >= 0) & (den > 0)
        t = np.where(hit, q.c0 / np.where(hit, den, 1.0), 0.0)
        local = o + t[:, None] * d
        p = q.centre + local
        grad = q.m * local
    p = np.where(hit[:, None], p, 0.0)
    return hit, t, p, np.where(hit[:, None], grad, 0.0)


def _to_uv(camera: Camera, pxy: np.ndarray) -> np.ndarray:
    rot = math.radians(camera.rotation_deg)
    c, s = math.cos(rot), math.sin(rot)
    m = camera.texture_scale * np.array([[c, -s], [s, c]])
    return pxy @ m.T


def scene_inputs(camera: Camera, width: int, height: int, x, y, dtype=np.float32) -> dict:
    """Shading inputs at continuous pixel coordinates (x, y), flattened to n points.

    Keys: ``uv`` (n,2), ``position`` (n,3), ``normal`` (n,3), ``light_dir`` (n,3,
    normalized), ``view_dir`` (n,3, unit, from P to the camera), ``time`` (n,),
    ``hit`` (n,) bool. For misses uv, position, normal and view_dir are zeros;
    light_dir and time are scene constants and keep their values everywhere.
    """
    d = _rays(camera, width, height, x, y)
    hit, _, pos, grad = _intersect(camera, width, height, d)
    q = None if camera.geometry == "plane" else quadric(camera, width, height)
    u0, v0, _, _ = _chart(camera, q, pos)
    chart = np.stack([u0, v0], axis=1)
    uv = np.where(hit[:, None], _to_uv(camera, chart) + np.asarray(camera.offset), 0.0)
    view = -d / np.linalg.norm(d, axis=1, keepdims=True)  # P = C + tD with t > 0
    n = len(d)
    normal = grad / np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-300)
    return {
        "uv": uv.astype(dtype),
        "position": pos.astype(dtype),
        "normal": normal.astype(dtype),
        "light_dir": np.broadcast_to(_light(camera), (n, 3)).astype(dtype),
        "view_dir": np.where(hit[:, None], view, 0.0).astype(dtype),
        "time": np.full(n, camera.time, dtype=dtype),
        "hit": hit,
    }


def jacobian(camera: Camera, width: int, height: int, x, y, dtype=np.float32) -> np.ndarray:
    """Analytic d(s,t)/d(x,y) per point, shape (n, 2, 2): [[ds/dx, ds/dy], [dt/dx, dt/dy]].

    Misses get a zero matrix.
    """
    _, _, r, u = camera_basis(camera)
    k = _pixel_step(camera, height)
    d = _rays(camera, width, height, x, y)
    hit, t, pos, grad = _intersect(camera, width, height, d)
    q = None if camera.geometry == "plane" else quadric(camera, width, height)
    _, _, gu, gv = _chart(camera, q, pos)
    along = np.einsum("ij,ij->i", grad, d)
    safe = np.where(hit, along, -1.0)
    cols = []
    for dd in (k * r, -k * u):  # dD/dx, dD/dy: constant over the image
        dt = -t * (grad @ dd) / safe  # implicit: ∇q·(dt D + t dD) = 0
        dp = dt[:, None] * d + t[:, None] * dd
        chart = np.stack([np.einsum("ij,ij->i", gu, dp), np.einsum("ij,ij->i", gv, dp)], axis=1)
        cols.append(_to_uv(camera, chart))
    jac = np.stack(cols, axis=2)
    jac[~hit] = 0.0
    return jac.astype(dtype)


def footprint(camera: Camera, width: int, height: int, x, y, sigma_px: float = 0.5,
              convention: str = "diagonal", dtype=np.float32) -> np.ndarray:
    """Texture-space footprint (σ_s, σ_t) per point, shape (n, 2); 0 for misses.

    ``"diagonal"`` (clbl's default, docs/method.md section 2): the marginal standard
    deviations of the Gaussian σ_px² J Jᵀ, σ_s = σ_px·sqrt((∂s/∂x)² + (∂s/∂y)²).
    ``"l1"`` (Dorn et al.'s fwidth): σ_s = |∂s/∂x| + |∂s/∂y|, independent of σ_px.
    """
    jac = jacobian(camera, width, height, x, y, dtype=np.float64)
    if convention == "diagonal":
        sig = sigma_px * np.sqrt(np.sum(jac**2, axis=2))
    elif convention == "l1":
        sig = np.sum(np.abs(jac), axis=2)
    else:
        raise ValueError(
            f"unknown footprint convention {convention!r}; known: {', '.join(FOOTPRINT_CONVENTIONS)}"
        )
    return sig.astype(dtype)


def footprint_cross(camera: Camera, width: int, height: int, x, y, sigma_px: float = 0.5,
                    convention: str = "diagonal", dtype=np.float32) -> np.ndarray:
    """The footprint covariance's cross term Σ_st = σ_px² (∂s/∂x ∂t/∂x + ∂s/∂y ∂t/∂y) per point,
    shape (n,): with :func:`footprint`'s (σ_s, σ_t), Σ = σ_px² J Jᵀ whole (0 under ``"l1"``,
    which has no covariance, and for misses)."""
    if convention not in FOOTPRINT_CONVENTIONS:
        raise ValueError(
            f"unknown footprint convention {convention!r}; known: {', '.join(FOOTPRINT_CONVENTIONS)}"
        )
    jac = jacobian(camera, width, height, x, y, dtype=np.float64)
    if convention == "l1":
        return np.zeros(len(jac), dtype)
    return (sigma_px ** 2 * np.einsum("ij,ij->i", jac[:, 0], jac[:, 1])).astype(dtype)


def camera_params(camera: Camera, width: int, height: int) -> np.ndarray:
    """Pack the camera for ``scene.cl``: float32 array of CAMERA_PARAMS_LEN, in the slots of
    CAMERA_LAYOUT:

        POS    camera position C        K      k = 2 tan(fov/2) / H
        F      forward F                W, H   image width and height, pixels
        R      right R                  SCALE  texture_scale
        U      up U                     COS, SIN  cos and sin of the rotation
        OFFSET added to uv              LIGHT  light direction, normalized
        TIME   time                     HORIZON  horizon row y_h = H/2 - tan(pitch)/k
        DZDY   dD.z/dy = -k U.z         GEOMETRY  index in GEOMETRIES
        RADIUS quadric radius r         C0     quadric c0 = q(C - centre) - r²
        CENTRE quadric centre           (RADIUS, C0 and CENTRE are 0 for the plane)

    HORIZON and DZDY let the kernel form D.z = (y - y_h)·dD.z/dy without the
    cancellation of F.z + b U.z near the horizon, where float32 would lose
    most digits of t = -height/D.z (valid because R.z = 0: the camera never rolls).
    """
    c, f, r, u = camera_basis(camera)
    rot = math.radians(camera.rotation_deg)
    out = np.zeros(CAMERA_PARAMS_LEN, dtype=np.float64)
    out[CAM_POS:CAM_POS + 3], out[CAM_F:CAM_F + 3] = c, f
    out[CAM_R:CAM_R + 3], out[CAM_U:CAM_U + 3] = r, u
    out[CAM_K], out[CAM_W], out[CAM_H] = _pixel_step(camera, height), width, height
    out[CAM_SCALE], out[CAM_COS], out[CAM_SIN] = camera.texture_scale, math.cos(rot), math.sin(rot)
    out[CAM_OFFSET:CAM_OFFSET + 2] = camera.offset
    out[CAM_LIGHT:CAM_LIGHT + 3] = _light(camera)
    out[CAM_TIME] = camera.time
    out[CAM_HORIZON] = height / 2 + f[2] / (u[2] * out[CAM_K])
    out[CAM_DZDY] = -out[CAM_K] * u[2]
    out[CAM_GEOMETRY] = GEOMETRIES.index(camera.geometry)
    if camera.geometry in QUADRICS:
        q = quadric(camera, width, height)
        out[CAM_RADIUS], out[CAM_C0] = q.radius, q.c0
        out[CAM_CENTRE:CAM_CENTRE + 3] = q.centre
    return out.astype(np.float32)
