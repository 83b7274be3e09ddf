"""Image error against a ground truth: RMSE, PSNR and a false-colour error heatmap.

The protocol (docs/method.md section 6) scores a shader by RMSE over pixels, channels and views
with both images clamped to [0, 1] first, so that out-of-range values a display could never show
neither earn nor cost anything. Per-view figures use the same definition on one view at a time.
NaN pixels are not hidden: they make the RMSE NaN so a broken shader cannot look good.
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
    """Validate shapes and return float64 arrays clamped to [0, 1], both with a channel axis."""
    pair = []
    for name, value in (("image", image), ("reference", reference)):
        a = np.asarray(value, dtype=np.float64)
        if a.ndim not in allowed_ndim:
            dims = " or ".join(map(str, allowed_ndim))
            raise ValueError(f"{name} must have {dims} dimensions, got shape {a.shape}")
        if a.size == 0:
            raise ValueError(f"{name} is empty: {a.shape}")
        pair.append(np.clip(_with_channels(a, grey_ndim), 0.0, 1.0))
    _check_pair(*pair)
    return pair


def rmse(image, reference) -> float:
    """Root-mean-square error over all pixels, channels and views, after clamping to [0, 1].

    Accepts (H, W), (H, W, C) or (V, H, W, C); both arguments must have the same shape, except
    that an (H, W) grey image equals an (H, W, 1) one.
    """
    a, b = _prepare(image, reference, grey_ndim=2, allowed_ndim=(2, 3, 4))
    return float(np.sqrt(np.mean((a - b) ** 2)))


def rmse_per_view(images, references) -> list[float]:
    """RMSE of each view of a (V, H, W) or (V, H, W, C) stack, clamped as in :func:`rmse`."""
    a, b = _prepare(images, references, grey_ndim=3, allowed_ndim=(3, 4))
    per_view = np.sqrt(np.mean((a - b) ** 2, axis=(1, 2, 3)))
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
    error = np.sqrt(np.mean((a - b) ** 2, axis=-1))
    if vmax is None:
        # A perfect match would divide by zero; any tiny positive scale maps it to black.
        vmax = float(np.nanmax(error)) if np.any(np.isfinite(error)) else 0.0
        vmax = vmax if vmax > 0.0 else 1e-6
    elif not vmax > 0.0:
        raise ValueError(f"vmax must be > 0, got {vmax}")
    # A NaN pixel is shown as the worst error rather than silently as black.
    scaled = np.clip(np.nan_to_num(error / vmax, nan=1.0), 0.0, 1.0)
    colours = matplotlib.colormaps["inferno"](scaled)[..., :3]
    return np.ascontiguousarray(colours, dtype=np.float32)
