"""Counting non-finite pixels (NaN, +Inf, -Inf) of rendered images.

A shader can produce them (``sqrt(-1.0)``, ``pow(-1.0, 0.5)``, ``mod(x, 0.0)``,
``normalize(vec2(0))``, ``1.0 / 0.0``); the error metric scores such a value as the
largest error (:mod:`clbl.metrics.error`), and the reports say how many pixels were
affected and where one of them is, so the user can find the expression at fault.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class NonFinite:
    """Pixels of a (V, H, W, C) stack with any non-finite channel, and the first of them."""

    pixels: int  # pixels with at least one non-finite channel
    nan: int  # of those, pixels with a NaN channel
    first: tuple[int, int, int] | None  # (view index, x, y) of the first, in view/row order

    def as_dict(self, view_names) -> dict:
        out = {"pixels": self.pixels, "nan": self.nan, "inf": self.pixels - self.nan}
        if self.first is not None:
            v, x, y = self.first
            out["first"] = {"view": view_names[v], "x": x, "y": y}
        return out


def count_nonfinite(images: np.ndarray) -> NonFinite:
    """Count the pixels of ``images`` (V, H, W, C) that have a NaN or infinite channel."""
    a = np.asarray(images)
    bad = ~np.isfinite(a).all(axis=-1)
    count = int(bad.sum())
    if not count:
        return NonFinite(0, 0, None)
    nan = int(np.isnan(a).any(axis=-1).sum())
    v, y, x = (int(i) for i in np.unravel_index(int(np.argmax(bad)), bad.shape))
    return NonFinite(count, nan, (v, x, y))


def describe(method: str, counts: dict) -> str:
    """One warning line for ``counts`` (as :meth:`NonFinite.as_dict` gives) of ``method``."""
    first = counts["first"]
    kinds = ", ".join(f"{counts[k]} {name}" for k, name in (("nan", "NaN"), ("inf", "Inf"))
                      if counts[k])
    return (f"warning: {method}: {counts['pixels']} pixel(s) not finite ({kinds}), e.g. view "
            f"{first['view']} x={first['x']} y={first['y']}; the metrics count each such "
            "value as an error of 1")
