"""Error and contrast by footprint octave: the pixels of a set of views grouped by the size of
their texture-space footprint, so that the near field, where a pattern shows, counts as much
as the far field, where it is a grey mean.

A flat or black image wins on RMSE wherever most pixels lie far from the camera (the paper's
receding plane): the far rows are many and their truth is nearly uniform, while the few near
rows hold the pattern.  Averaging the error over octaves of the footprint, each octave one
term, gives the near rows their say.  The same grouping tells where an image loses the
contrast the reference keeps (docs/evaluation.md).
"""

from __future__ import annotations

import numpy as np

from clbl.scene.camera import footprint

#: octaves of footprint size, from the smallest footprint in the views; pixels off the
#: surface (the sky) are one more group
MAX_OCTAVES = 8
#: a band where the reference varies (standard deviation above this) ...
CONTRAST_SHOWN = 0.05
#: ... loses its contrast when the image's deviation there is below this share of it
CONTRAST_KEPT = 0.5
#: how many standard errors of the variance estimate a band's noise-corrected variance must
#: exceed to be the pattern's (contrast_losses)
NOISE_SIGNIFICANCE = 3.0


def octaves(views, pixels: np.ndarray, sigma_px: float = 0.5,
            convention: str = "diagonal") -> np.ndarray:
    """(V, n) octave index of each of ``pixels`` (flat indices, row-major) in each view:
    floor(log2(σ / σ_min)) of the larger footprint axis, σ_min the smallest over all views,
    capped at MAX_OCTAVES - 1; MAX_OCTAVES for pixels off the surface."""
    sizes = []
    for view in views:
        x = (pixels % view.width).astype(np.float64) + 0.5
        y = (pixels // view.width).astype(np.float64) + 0.5
        sig = footprint(view.camera, view.width, view.height, x, y, sigma_px, convention,
                        dtype=np.float64)
        sizes.append(np.max(sig, axis=1))
    size = np.stack(sizes)
    hit = size > 0
    if not hit.any():
        return np.full(size.shape, MAX_OCTAVES, np.int32)
    smallest = size[hit].min()
    band = np.floor(np.log2(np.where(hit, size, smallest) / smallest)).astype(np.int32)
    return np.where(hit, np.clip(band, 0, MAX_OCTAVES - 1), MAX_OCTAVES).astype(np.int32)


def banded_rmse(squared: np.ndarray, bands: np.ndarray) -> np.ndarray:
    """RMS over the non-empty bands of each band's mean squared error: ``squared`` (k, V, n)
    squared errors per individual (channels averaged), ``bands`` (V, n); returns (k,)."""
    flat = bands.ravel()
    present = np.unique(flat)
    k = squared.shape[0]
    sq = squared.reshape(k, -1)
    per = np.stack([sq[:, flat == b].mean(axis=1) for b in present], axis=1)
    return np.sqrt(per.mean(axis=1))


def contrast_losses(image: np.ndarray, reference: np.ndarray, bands: np.ndarray,
                    twin: np.ndarray | None = None,
                    against: np.ndarray | None = None) -> list[dict]:
    """The bands where ``reference`` varies and ``image`` has lost most of it: image and
    reference (V, n, C), values clamped to [0, 1]; each loss as {band, reference, image}
    (standard deviations over the band's pixels, channels averaged).  ``twin``, a reference
    rendered with other samples, measures the reference's own sampling noise, which is not
    the pattern's contrast: where a few samples a pixel alias, the reference varies from
    pixel to pixel, and a correct band-limited image, which is smooth there, does not.
    ``against``, another image (the shader itself at one sample): a band counts only where
    ``image`` is also further from the reference than it, so that a grey band where the
    alternative is aliasing noise (no nearer the pattern) is no loss of what it showed."""
    out = []
    img = np.clip(np.nan_to_num(image, nan=0.0), 0, 1)
    ref = np.clip(np.nan_to_num(reference, nan=0.0), 0, 1)
    if twin is not None:
        twin = np.clip(np.nan_to_num(twin, nan=0.0), 0, 1)
    if against is not None:
        against = np.clip(np.nan_to_num(against, nan=1.0), 0, 1)
    for b in np.unique(bands):
        if b == MAX_OCTAVES:
            continue  # the sky is no pattern
        mine = bands == b
        if mine.sum() < 16:
            continue
        count = int(mine.sum())
        variance = np.var(ref[mine], axis=0)
        if twin is not None:  # var(ref − twin) = 2 · the noise's variance
            noise = 0.5 * np.var(ref[mine] - twin[mine], axis=0)
            # what is left must stand out of the variances' own sampling error (relative
            # sqrt(2/(m-1)) over m pixels): a far band of a few dozen pixels, where 16
            # samples a pixel are noise of deviation 0.12 on a 0/1 pattern, otherwise keeps
            # "contrast" that is that noise estimated short
            variance = variance - noise
            variance = np.where(variance > NOISE_SIGNIFICANCE * np.sqrt(2 / (count - 1))
                                * noise, variance, 0.0)
        r = float(np.mean(np.sqrt(variance)))
        i = float(np.mean(np.std(img[mine], axis=0)))
        if against is not None and np.mean((img[mine] - ref[mine]) ** 2) <= np.mean(
                (against[mine] - ref[mine]) ** 2):
            continue
        if r > CONTRAST_SHOWN and i < CONTRAST_KEPT * r:
            out.append({"band": int(b), "reference": round(r, 4), "image": round(i, 4)})
    return out


def describe_loss(method: str, losses: list[dict], where: str = "") -> str:
    """One warning line for a method's contrast losses (``where``: "training ", ...)."""
    worst = min(losses, key=lambda l: l["image"] / max(l["reference"], 1e-9))
    octs = ", ".join(str(l["band"]) for l in losses)
    return (f"warning: {where}{method} loses the contrast the truth keeps: footprint octave(s) "
            f"{octs} (worst: deviation {worst['image']:.3f} where the truth's is "
            f"{worst['reference']:.3f}); it is flatter than the pattern there")
