"""Perceptual image error beside RMSE: mean FLIP and SSIM against the ground truth.

- **FLIP** (Andersson et al., *FLIP: A Difference Evaluator for Alternating Images*, HPG 2020),
  through NVIDIA's ``flip-evaluator``: the LDR variant at its default 67 pixels per degree,
  which takes the images as sRGB display values, as clbl writes them to PNG. Its per-pixel map
  is in [0, 1]; the figure is the map's mean. It models how visible a difference is when the two
  images alternate on screen: edges and fine detail weigh more than a flat offset.
- **SSIM** (Wang et al. 2004), through scikit-image: Gaussian weights (σ = 1.5 pixels), the
  population covariance, data range 1, per channel and averaged. 1 is a perfect match.

Both are computed per view and averaged over views. As in :mod:`clbl.metrics.error`, both images
are clamped to [0, 1] first, and a non-finite value counts as the worst error it can: it is
replaced by whichever of 0 and 1 is farther from the reference's value. A grey image is
compared as grey RGB. RMSE stays the fitting objective (docs/evaluation.md).
"""

from __future__ import annotations

import numpy as np

from clbl.metrics.error import _prepare

#: the settings both metrics use, recorded beside the figures
SETTINGS: dict[str, dict] = {"flip": {"dynamic_range": "LDR", "ppd": 67.0}, "ssim": {
    "gaussian_weights": True, "sigma": 1.5, "use_sample_covariance": False, "data_range": 1.0}}


def _display(image: np.ndarray, reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both (H, W, C) images as float32 display RGB in [0, 1] (see the module docstring)."""
    ref = np.asarray(reference, np.float64)
    img = np.asarray(image, np.float64)
    ref_bad = ~np.isfinite(ref)
    ref = np.where(ref_bad, 0.0, np.clip(ref, 0.0, 1.0))
    worst = np.where(ref > 0.5, 0.0, 1.0)
    img = np.where(np.isfinite(img), np.clip(img, 0.0, 1.0), worst)
    img = np.where(ref_bad, 1.0, img)  # a broken reference value: an error of 1 for everyone
    if img.shape[-1] == 1:
        img, ref = np.repeat(img, 3, axis=-1), np.repeat(ref, 3, axis=-1)
    return img.astype(np.float32), ref.astype(np.float32)


def flip_map(image, reference) -> np.ndarray:
    """FLIP's (H, W) error map of one view, values in [0, 1]."""
    import flip_evaluator

    a, b = _prepare(image, reference, grey_ndim=2, allowed_ndim=(2, 3))
    img, ref = _display(a, b)
    error, _, _ = flip_evaluator.evaluate(ref, img, SETTINGS["flip"]["dynamic_range"],
                                          applyMagma=False, computeMeanError=False,
                                          parameters={"ppd": SETTINGS["flip"]["ppd"]})
    return np.asarray(error, np.float32).reshape(img.shape[:2])


def ssim(image, reference) -> float:
    """SSIM of one (H, W[, C]) view against its reference."""
    from skimage.metrics import structural_similarity

    a, b = _prepare(image, reference, grey_ndim=2, allowed_ndim=(2, 3))
    img, ref = _display(a, b)
    s = SETTINGS["ssim"]
    side = min(img.shape[:2])
    window = min(7, side - (1 - side % 2))  # skimage needs an odd window within the image
    return float(structural_similarity(
        ref, img, channel_axis=-1, win_size=window, gaussian_weights=s["gaussian_weights"],
        sigma=s["sigma"], use_sample_covariance=s["use_sample_covariance"],
        data_range=s["data_range"]))


def flip_heatmap(error_map: np.ndarray) -> np.ndarray:
    """A FLIP map in FLIP's own colours ('magma', 0 black to 1 white): H x W x 3 float32."""
    import matplotlib

    colours = matplotlib.colormaps["magma"](np.clip(error_map, 0.0, 1.0))[..., :3]
    return np.ascontiguousarray(colours, dtype=np.float32)


def per_view(images, references) -> dict[str, list]:
    """FLIP maps, mean FLIP and SSIM of each view of (V, H, W[, C]) stacks."""
    maps = [flip_map(a, b) for a, b in zip(images, references)]
    return {"flip_maps": maps, "flip": [float(m.mean()) for m in maps],
            "ssim": [ssim(a, b) for a, b in zip(images, references)]}
