"""Image files (float EXR for exact data, 8-bit PNG for viewing) and output folders."""

from clbl.io.images import ImageError, read_image, write_image
from clbl.io.outdir import OutputError, prepare_output

__all__ = ["ImageError", "OutputError", "prepare_output", "read_image", "write_image"]
