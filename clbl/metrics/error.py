"""Image error against a ground truth: RMSE, PSNR and a false-colour error heatmap.

The protocol (docs/method.md section 6) scores a shader by RMSE over pixels, channels and views
with both images clamped to [0, 1] first, so that out-of-range values a display could never show
neither earn nor cost anything. Per-view figures use the same definition on one view at a time.

A non-finite value (NaN, +Inf or -Inf, in either image) is not a colour: it counts as the largest
error the clamped scale allows, 1, in its channel.  So a broken pixel is neither hidden (as
excluding it would) nor allowed to turn the whole figure into NaN (one NaN pixel among a million
would otherwise erase every other difference); the heatmap shows it as the worst error, and
:func:`clbl.metrics.nonfinite.count_nonfinite` counts such pixels for the report.
"""

from __future__ import annotations

import math

import matplotlib
import numpy as np


def _with_channels(a: np.ndarray, grey_ndim: int) -> np.ndarray:
    """Append a channel axis when ``a`` has ``grey_ndim`` dimensions (a grey image)."""
    return a[..., np.newaxis] if a.ndim == grey_ndim else a


def _check_pair(image: np.ndarray, reference: np.ndarray) -> None:
    if image.shape == reference.shape:
        return
    if image.shape[:-1] == reference.shape[:-1]:
        raise ValueError(
            f"channel count differs: image has {image.shape[-1]}, reference has"
            f" {reference.shape[-1]} (grey and RGB cannot be compared)"
        )
    raise ValueError(f"shape mismatch: image {image.shape} vs reference {reference.shape}")


def _prepare(image, reference, grey_ndim: int, allowed_ndim: tuple[int, ...]):
    """Validate shapes and return both arrays with a channel axis (dtype kept: float32 images
    of a whole view set would double in float64 all at once)."""
    pair = []
    for name, value in (("image", image), ("reference", reference)):
        a = np.asarray(value)
        if a.dtype.kind != "f":
            a = a.astype(np.float64)
        if a.ndim not in allowed_ndim:
            dims = " or ".join(map(str, allowed_ndim))
            raise ValueError(f"{name} must have {dims} dimensions, got shape {a.shape}")
        if a.size == 0:
            raise ValueError(f"{name} is empty: {a.shape}")
        pair.append(_with_channels(a, grey_ndim))
    _check_pair(*pair)
    return pair


def _errors(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-value error |clamp(a) - clamp(b)| in float64, 1 where either value is non-finite."""
    a, b = a.astype(np.float64), b.astype(np.float64)
    broken = ~(np.isfinite(a) & np.isfinite(b))
    error = np.abs(np.clip(a, 0.0, 1.0) - np.clip(b, 0.0, 1.0))
    error[broken] = 1.0
    return error


def _view_sums(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Sum of squared errors of each view of (V, H, W, C) stacks, one view at a time so the
    float64 temporaries stay the size of one view."""
    return np.array([np.sum(_errors(x, y) ** 2) for x, y in zip(a, b)])


def rmse(image, reference) -> float:
    """Root-mean-square error over all pixels, channels and views, after clamping to [0, 1];
    a non-finite value counts as an error of 1 (see the module docstring).

    Accepts (H, W), (H, W, C) or (V, H, W, C); both arguments must have the same shape, except
    that an (H, W) grey image equals an (H, W, 1) one.
    """
    a, b = _prepare(image, reference, grey_ndim=2, allowed_ndim=(2, 3, 4))
    if a.ndim == 3:
        a, b = a[np.newaxis], b[np.newaxis]
    return float(np.sqrt(np.sum(_view_sums(a, b)) / a.size))


def rmse_per_view(images, references) -> list[float]:
    """RMSE of each view of a (V, H, W) or (V, H, W, C) stack, clamped as in :func:`rmse`."""
    a, b = _prepare(images, references, grey_ndim=3, allowed_ndim=(3, 4))
    per_view = np.sqrt(_view_sums(a, b) / a[0].size)
    return [float(v) for v in per_view]


def psnr(rmse_value: float, peak: float = 1.0) -> float:
    """Peak signal-to-noise ratio in dB for an RMSE; infinite for a perfect match."""
    if not rmse_value >= 0.0:  # also rejects NaN
        raise ValueError(f"rmse must be >= 0, got {rmse_value}")
    if not peak > 0.0:
        raise ValueError(f"peak must be > 0, got {peak}")
    if rmse_value == 0.0:
        return math.inf
    return 20.0 * math.log10(peak / rmse_value)


def error_heatmap(image, reference, vmax: float | None = None) -> np.ndarray:
    """Colour each pixel by its RMS error over channels through 'inferno'; H x W x 3 float32.

    Errors are divided by ``vmax`` (default: the largest error, so the map uses the full colour
    range) and saturate above it. Pass the same ``vmax`` to compare several heatmaps.
    """
    a, b = _prepare(image, reference, grey_ndim=2, allowed_ndim=(2, 3))
    error = np.sqrt(np.mean(_errors(a, b) ** 2, axis=-1))
    if vmax is None:
        # A perfect match would divide by zero; any tiny positive scale maps it to black.
        vmax = float(np.max(error))
        vmax = vmax if vmax > 0.0 else 1e-6
    elif not 0.0 < vmax < math.inf:
        raise ValueError(f"vmax must be finite and > 0, got {vmax}")
    scaled = np.clip(error / vmax, 0.0, 1.0)
    colours = matplotlib.colormaps["inferno"](scaled)[..., :3]
    return np.ascontiguousarray(colours, dtype=np.float32)
