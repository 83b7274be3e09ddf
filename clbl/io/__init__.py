"""Image files: float EXR for exact data, 8-bit PNG for viewing."""

from clbl.io.images import ImageError, read_image, write_image

__all__ = ["ImageError", "read_image", "write_image"]
