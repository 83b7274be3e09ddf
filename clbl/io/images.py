"""Reading and writing images (EXR for exact float data, PNG for viewing) through OpenImageIO.

OpenImageIO reports failure through return values and ``geterror()`` rather than exceptions, so
every call here is checked and turned into an :class:`ImageError` naming the file. Writes go to a
temporary file in the destination folder and are moved into place with ``os.replace``, so an
interrupted run never leaves a truncated image where a report expects a good one.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

# Extension -> OIIO pixel type written. EXR keeps full float32; PNG is for looking at.
_FORMATS = {".exr": "float", ".png": "uint8"}


class ImageError(RuntimeError):
    """An image could not be read or written; the message names the file and the cause."""


def _oiio_message(obj=None) -> str:
    """Drain OIIO's per-object and global error queues (reading them also clears them)."""
    parts = []
    if obj is not None:
        parts.append(obj.geterror())
    parts.append(oiio.geterror())
    return "; ".join(p.strip() for p in parts if p and p.strip()) or "unknown OpenImageIO error"


def _extension(path: Path) -> str:
    ext = path.suffix.lower()
    if ext not in _FORMATS:
        supported = ", ".join(sorted(_FORMATS))
        raise ImageError(f"{path}: unsupported image extension {ext!r} (supported: {supported})")
    return ext


def _as_hwc(array) -> np.ndarray:
    """Give the pixels an explicit channel axis: OIIO reads a 2-D array with the wrong strides."""
    a = np.asarray(array)
    if a.dtype.kind != "f":
        # Integer input is almost always 0..255 data that would silently clamp to white.
        raise TypeError(f"image data must be floating point, got dtype {a.dtype}")
    if a.ndim == 2:
        a = a[:, :, np.newaxis]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4):
        raise ValueError(f"image must be H x W or H x W x C with C in (1, 3, 4), got {a.shape}")
    if a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"image must not be empty, got {a.shape}")
    return a


def _encode(pixels: np.ndarray, ext: str) -> np.ndarray:
    if ext == ".exr":
        return np.ascontiguousarray(pixels, dtype=np.float32)
    # NaN has no 8-bit value; black makes a broken pixel visible without crashing the write.
    clamped = np.clip(np.nan_to_num(pixels.astype(np.float64), nan=0.0), 0.0, 1.0)
    return np.ascontiguousarray(np.round(clamped * 255.0).astype(np.uint8))


def _spec(data: np.ndarray, ext: str) -> oiio.ImageSpec:
    height, width, channels = data.shape
    spec = oiio.ImageSpec(width, height, channels, _FORMATS[ext])
    if channels == 4:
        # Our alpha is straight; without this OIIO would treat PNG colour as premultiplied.
        spec.attribute("oiio:UnassociatedAlpha", 1)
    return spec


def _write_oiio(tmp: Path, final: Path, data: np.ndarray, ext: str) -> None:
    out = oiio.ImageOutput.create(str(tmp))
    if out is None:
        raise ImageError(f"{final}: cannot create writer: {_oiio_message()}")
    if not out.open(str(tmp), _spec(data, ext)):
        raise ImageError(f"{final}: cannot open for writing: {_oiio_message(out)}")
    ok = out.write_image(data)
    message = "" if ok else _oiio_message(out)
    closed = out.close()
    if not ok:
        raise ImageError(f"{final}: write failed: {message}")
    if not closed:
        raise ImageError(f"{final}: close failed: {_oiio_message(out)}")


def _make_parent(path: Path) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ImageError(f"{path}: cannot create folder {path.parent}: {exc}") from exc


def write_image(path, array) -> None:
    """Write an H x W or H x W x C (C in 1, 3, 4) float image; the format follows the extension.

    ``.exr`` stores float32 exactly; ``.png`` stores ``round(clamp(v, 0, 1) * 255)``.
    """
    path = Path(path)
    ext = _extension(path)
    data = _encode(_as_hwc(array), ext)
    _make_parent(path)
    # Same folder so os.replace is an atomic rename; the real extension so OIIO picks the format.
    tmp = path.with_name(f".{path.stem}.{secrets.token_hex(6)}.tmp{ext}")
    try:
        _write_oiio(tmp, path, data, ext)
        os.replace(tmp, path)
    except OSError as exc:
        raise ImageError(f"{path}: cannot move finished image into place: {exc}") from exc
    finally:
        tmp.unlink(missing_ok=True)


def read_image(path) -> np.ndarray:
    """Read an image as float32 H x W x C; 8- and 16-bit files are scaled to [0, 1]."""
    path = Path(path)
    _extension(path)
    if not path.is_file():
        raise ImageError(f"{path}: no such image file")
    config = oiio.ImageSpec()
    # Return alpha as stored rather than premultiplying it into the colour channels.
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    if inp is None:
        raise ImageError(f"{path}: cannot open image: {_oiio_message()}")
    pixels = inp.read_image(format="float")
    message = "" if pixels is not None else _oiio_message(inp)
    inp.close()
    if pixels is None:
        raise ImageError(f"{path}: cannot read pixels: {message}")
    pixels = np.asarray(pixels, dtype=np.float32)
    if pixels.ndim == 2:
        pixels = pixels[:, :, np.newaxis]
    return pixels
