"""Output folders, checked before the work that fills them.

A command that renders for minutes and then finds it cannot write its results
loses that work; so every command that writes calls :func:`prepare_output`
first, which creates the folder and writes (and removes) a probe file in it.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


class OutputError(OSError):
    """An output location that cannot be written; the message names it and why."""


def prepare_output(path, option: str = "-o") -> Path:
    """Create the folder ``path`` (and its parents) and check a file can be written in it."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{option} {path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path, prefix=".clbl-probe.")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise OutputError(f"{option} {path}: cannot write there: {reason}") from None
    return path
