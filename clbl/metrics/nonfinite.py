"""Counting non-finite pixels (NaN, +Inf, -Inf) of rendered images.

A shader can produce them (``sqrt(-1.0)``, ``pow(-1.0, 0.5)``, ``mod(x, 0.0)``,
``normalize(vec2(0))``, ``1.0 / 0.0``); the error metric scores such a value as the
largest error (:mod:`clbl.metrics.error`), and the reports say how many pixels were
affected and where one of them is, so the user can find the expression at fault.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from clbl.bandlimit.screen import resolve_screen_derivatives
from clbl.ir.elaborate import elaborate
from clbl.ir.evaluate import evaluate_ir, node_values
from clbl.scene import footprint, footprint_cross, pixel_centers, scene_inputs, view_set


@dataclass(frozen=True)
class NonFinite:
    """Pixels of a (V, H, W, C) stack with any non-finite channel, and the first of them."""

    pixels: int  # pixels with at least one non-finite channel
    nan: int  # of those, pixels with a NaN channel
    first: tuple[int, int, int] | None  # (view index, x, y) of the first, in view/row order
    channels: tuple[int, ...] = ()  # pixels not finite in each channel (r, g, b)

    def as_dict(self, view_names) -> dict:
        out: dict[str, object] = {"pixels": self.pixels, "nan": self.nan, "inf": self.pixels - self.nan}
        if self.channels:
            out["channels"] = list(self.channels)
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
    per = tuple(int(n) for n in (~np.isfinite(a)).reshape(-1, a.shape[-1]).sum(axis=0))
    return NonFinite(count, nan, (v, x, y), per)


def describe(method: str, counts: dict) -> str:
    """One warning line for ``counts`` (as :meth:`NonFinite.as_dict` gives) of ``method``."""
    first = counts["first"]
    kinds = ", ".join(f"{counts[k]} {name}" for k, name in (("nan", "NaN"), ("inf", "Inf"))
                      if counts[k])
    per = counts.get("channels", [])
    if len(per) > 1:  # which channels: a grey shader has one
        kinds += "; by channel " + ", ".join(f"{'rgba'[i]} {n}" for i, n in enumerate(per))
    return (f"warning: {method}: {counts['pixels']} pixel(s) not finite ({kinds}), e.g. view "
            f"{first['view']} x={first['x']} y={first['y']}; the metrics count each such "
            "value as an error of 1")


def first_nonfinite_node(root, inputs: dict, n: int):
    """The first node (children before parents) of the IR ``root`` that makes a NaN or an
    infinity of finite arguments on the per-point ``inputs``, with the share of points where it
    does; None when every value is finite."""
    for node, value, args in node_values(root, inputs, n):
        if value.dtype.kind != "f":
            continue
        bad = ~np.isfinite(value.reshape(n, -1)).all(axis=1)
        if not bad.any():
            continue
        ok = np.ones(n, bool)
        for a in args:
            if a.dtype.kind == "f":
                ok &= np.isfinite(a.reshape(n, -1)).all(axis=1)
        fresh = bad & ok
        if fresh.any():
            return node, float(np.mean(bad))
    return None


def scene_nonfinite(shader, size: int = 48):
    """Where ``shader`` itself computes NaN or infinity on the paper views (numpy, at
    ``size``² pixels, no device): (share of surface pixels, the node that makes the first
    one, its share) or None."""
    # before canonical forms: its nodes keep their spans
    source = resolve_screen_derivatives(elaborate(shader.checked))
    xs, ys = pixel_centers(size, size, np.float64)
    found, total, bad_total = None, 0, 0
    for view in view_set("paper", size, size):
        inputs = scene_inputs(view.camera, size, size, xs.ravel(), ys.ravel())
        # (the footprint, for a shader that reads it: dFdx, fwidth)
        inputs["sigma"] = footprint(view.camera, size, size, xs.ravel(), ys.ravel())
        inputs["sigma_st"] = footprint_cross(view.camera, size, size, xs.ravel(), ys.ravel())
        hit = inputs.pop("hit")
        points = {k: v[hit] for k, v in inputs.items()}
        n = int(hit.sum())
        if not n:
            continue
        with np.errstate(all="ignore"):
            values = np.asarray(evaluate_ir(shader.root, points)).reshape(n, -1)
        bad = ~np.isfinite(values).all(axis=1)
        total, bad_total = total + n, bad_total + int(bad.sum())
        if bad.any() and found is None:
            with np.errstate(all="ignore"):
                found = first_nonfinite_node(source, points, n)
    if not bad_total:
        return None
    return bad_total / total, found
