"""Image and metrics outputs of an evaluation, written atomically."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from clbl import jsontext
from clbl.io import write_image
from clbl.metrics import error_heatmap, perceptual
from clbl.protocol import Evaluation, Motion


def write_bytes(path: Path, data: bytes) -> None:
    """Write a file atomically: a crash never leaves a truncated file behind."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would hide results from other users
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: Path, text: str) -> None:
    """Write a UTF-8 text file atomically."""
    write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, data) -> None:
    write_text(path, jsontext.dumps(data, indent=2) + "\n")


def write_images(ev: Evaluation, out: Path) -> dict[str, dict[str, Path]]:
    """EXR + PNG per view and method, plus heatmaps of the absolute error (``_error``, inferno,
    0 to 0.5) and of FLIP (``_flip``, magma, 0 to 1); returns the PNG paths."""
    truth = ev.images["truth"]
    paths: dict[str, dict[str, Path]] = {}
    for vi, view in enumerate(ev.views):
        folder = out / view.name.replace("/", "_")
        entry = paths.setdefault(view.name, {})
        for method, images in ev.shown_images().items():
            for ext in ("exr", "png"):
                write_image(folder / f"{method}.{ext}", images[vi])
            entry[method] = folder / f"{method}.png"
            if method != "truth":
                heat = folder / f"{method}_error.png"
                write_image(heat, error_heatmap(images[vi], truth[vi], vmax=0.5))
                entry[f"{method}_error"] = heat
                if method in ev.perceptual:
                    flip = folder / f"{method}_flip.png"
                    write_image(flip, perceptual.flip_heatmap(
                        ev.perceptual[method]["flip_maps"][vi]))
                    entry[f"{method}_flip"] = flip
    return paths


def write_motion_preview(motion: Motion, path: Path, methods, frame_ms: int = 100) -> Path:
    """An animated PNG of the path's frames, the ``methods`` side by side and labelled, looping
    (Pillow's APNG writer; browsers play it in an <img>)."""
    import io

    import numpy as np
    from PIL import Image, ImageDraw

    images = motion.evaluation.images
    strips = []
    for k in range(len(motion.evaluation.views)):
        tiles = []
        for m in methods:
            tile = np.nan_to_num(np.clip(images[m][k], 0.0, 1.0), nan=1.0)
            if tile.shape[-1] == 1:
                tile = np.repeat(tile, 3, axis=-1)
            tiles.append(np.pad(tile[..., :3], ((14, 0), (0, 2), (0, 0)), constant_values=1.0))
        frame = Image.fromarray((np.concatenate(tiles, axis=1) * 255 + 0.5).astype(np.uint8))
        draw = ImageDraw.Draw(frame)
        width = tiles[0].shape[1]
        for i, m in enumerate(methods):
            draw.text((i * width + 3, 1), f"{m} {k}", fill=(0, 0, 0))
        strips.append(frame)
    buf = io.BytesIO()
    strips[0].save(buf, format="PNG", save_all=True, append_images=strips[1:],
                   duration=frame_ms, loop=0)
    write_bytes(path, buf.getvalue())
    return path
