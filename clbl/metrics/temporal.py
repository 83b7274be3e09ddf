"""Temporal error of a frame sequence: flicker against the ground truth's own motion.

A still's error says nothing of how a method looks in motion: sparse samples of a pattern finer
than the pixels change from frame to frame however slowly the camera moves, which the eye sees as
crawling and flicker, while a blurred but stable image does not flicker at all.  clbl measures it
as the **flicker**: the RMS, over frame pairs, pixels and channels, of the difference between a
method's frame-to-frame change and the ground truth's,

    flicker = sqrt(mean over k ≥ 1 of ((I_k − I_{k−1}) − (G_k − G_{k−1}))²),

so the true motion of the texture costs nothing, a static image of a moving texture costs the
whole motion, and temporal noise costs its full amplitude (docs/evaluation.md).  Values are
clamped to [0, 1] first and a non-finite value becomes the farthest of 0 and 1 from the ground
truth's, as in :mod:`clbl.metrics.error`.
"""

from __future__ import annotations

import numpy as np


def _display(frames: np.ndarray, truth: np.ndarray) -> np.ndarray:
    worst = np.where(np.clip(truth, 0, 1) > 0.5, 0.0, 1.0)
    return np.where(np.isfinite(frames), np.clip(frames, 0.0, 1.0), worst)


def flicker(frames, truth) -> float:
    """Flicker of (F, H, W[, C]) ``frames`` against the ground-truth ``truth`` frames."""
    a = np.asarray(frames, np.float64)
    g = np.asarray(truth, np.float64)
    if a.shape != g.shape:
        raise ValueError(f"shape mismatch: frames {a.shape} vs truth {g.shape}")
    if a.ndim < 3 or len(a) < 2:
        raise ValueError(f"flicker needs at least two frames of (F, H, W[, C]), got {a.shape}")
    g_ok = np.where(np.isfinite(g), np.clip(g, 0.0, 1.0), 0.0)
    a = _display(a, g)
    diff = np.diff(a, axis=0) - np.diff(g_ok, axis=0)
    return float(np.sqrt(np.mean(diff ** 2)))
