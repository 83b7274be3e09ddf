"""Output folders, checked before the work that fills them, and never holding stale results.

A command that renders for minutes and then finds it cannot write its results
loses that work; so every command that writes calls :func:`prepare_output`
first, which creates the folder and writes (and removes) a probe file in it.

A command run again into the folder of an earlier one must not show the earlier run's files as
its own (a report linking the other shader's viewer and exported image).  So each command
records, as it ends however it ends, the entries it added to its folder (MANIFEST, beside them),
and the next one into that folder removes them first (``fresh``); files a person put there
are never in a manifest and stay.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

MANIFEST = ".clbl-outputs"  # the entries the last command into a folder added, a line each
_begun: dict[Path, set[str]] = {}  # folder -> the entries it held after its fresh start


class OutputError(OSError):
    """An output location that cannot be written; the message names it and why."""


def prepare_output(path, option: str = "-o", fresh: bool = False) -> Path:
    """Create the folder ``path`` (and its parents) and check a file can be written in it;
    ``fresh``: remove what the previous command into it added, and note what is left, for
    :func:`record_outputs`."""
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
    if fresh:
        _remove_previous(path)
        _begun[path] = set(os.listdir(path))
    return path


def _remove_previous(path: Path) -> None:
    try:
        names = (path / MANIFEST).read_text().splitlines()
    except OSError:
        return
    for name in names:
        if not name or "/" in name or name in (".", "..", MANIFEST):
            continue  # (a tampered manifest names nothing outside the folder)
        entry = path / name
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
    (path / MANIFEST).unlink(missing_ok=True)


def prepared(path) -> bool:
    """Whether this command has prepared ``path`` fresh (and so owns what is in it now)."""
    return Path(path) in _begun


def record_outputs() -> None:
    """Write each fresh folder's MANIFEST: the entries added since it was prepared (at the end
    of a command, also one interrupted or failed)."""
    for path, before in list(_begun.items()):
        try:
            added = sorted(set(os.listdir(path)) - before - {MANIFEST})
            if added:
                (path / MANIFEST).write_text("".join(f"{n}\n" for n in added))
        except OSError:
            pass  # (the folder went away meanwhile: nothing of it to keep track of)
        del _begun[path]
