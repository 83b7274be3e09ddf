"""The sweep's on-disk protocol under ``OUT/jobs/`` and the worker side of a job.

Part of :mod:`clbl.experiments.sweep`, whose docstring describes the protocol; everything here
runs in worker processes as well as in the sweep's own, so it imports nothing heavy.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import re
import shutil
import tempfile
import traceback
import uuid
from collections.abc import Callable, Mapping
from functools import cache
from pathlib import Path
from typing import Any

from clbl import jsontext

JOBS_DIR = "jobs"
CONFIG_FILE = "config.json"
RESULT_FILE = "result.json"
DONE_FILE = "DONE"
FAILED_FILE = "FAILED.json"
SUMMARY_FILE = "sweep.json"
EVENTS_FILE = "events.jsonl"
LOCK_FILE = ".sweep.lock"
TMP_TAG = ".tmp-"

DONE, SKIPPED, FAILED, CANCELLED, PENDING = "done", "skipped", "failed", "cancelled", "pending"
INTERRUPTED = "interrupted"

# A run's temporary dir: ".<job_id>.tmp-<worker pid>-<mkdtemp's letters>". The suffix holds no
# dot, so the last ".tmp-" is the tag even in a job id that contains one.
_RUN_DIR = re.compile(r"\.(?P<job_id>.+)\.tmp-(?P<pid>[0-9]+)-\w+")
STALE_TAG = "stale-"  # a job directory that a new commit moved aside, about to be removed
_ASIDE_DIR = re.compile(rf"\.(?P<job_id>.+){re.escape(TMP_TAG)}{STALE_TAG}\w+")


# --- files ----------------------------------------------------------------------------------

def _json_bytes(obj: Any) -> bytes:
    # Sorted keys and a fixed layout make a job's files byte-identical across runs and backends.
    return (jsontext.dumps(obj, indent=2, sort_keys=True) + "\n").encode()


def _read_json(path: Path) -> Any:
    return json.loads(path.read_bytes())


def _fsync_path(path: str | Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_tree(root: Path) -> None:
    """Make a job's files durable before the rename that publishes them."""
    for dirpath, _, filenames in os.walk(root):
        for name in filenames:
            _fsync_path(os.path.join(dirpath, name))
        _fsync_path(dirpath)


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old file or the new one, never half."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}{TMP_TAG}", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            os.fchmod(f.fileno(), 0o644)  # mkstemp's 0600 would hide results from other users
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    _fsync_path(path.parent)  # the rename itself must survive a power cut too


def _is_debris(path: Path) -> bool:
    return path.name.startswith(".") and TMP_TAG in path.name


def _remove_debris(out: Path) -> None:
    """Remove what interrupted jobs and writes left: temporary job dirs and temporary files."""
    for parent in (out, out / JOBS_DIR):
        for entry in parent.iterdir():
            if not _is_debris(entry):
                continue
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()


# --- the worker side ------------------------------------------------------------------------

def _split_job_fn(job_fn: str) -> tuple[str, str]:
    module, sep, name = job_fn.partition(":")
    if not (sep and module and name):
        raise ValueError(f"job function must be given as 'module:function', got {job_fn!r}")
    return module, name


@cache
def resolve_job_fn(job_fn: str) -> Callable[[dict, Path], dict]:
    """Import the job function once per worker process."""
    module, name = _split_job_fn(job_fn)
    fn = getattr(importlib.import_module(module), name)
    if not callable(fn):
        raise TypeError(f"job function {job_fn!r} is not callable")
    return fn


def error_record(exc: BaseException) -> dict:
    """What FAILED.json and sweep.json say about an exception."""
    kind = type(exc)
    return {
        "type": f"{kind.__module__}.{kind.__qualname__}",
        "message": str(exc),
        "traceback": "".join(traceback.format_exception(exc)),
    }


def _commit(tmp: Path, final: Path) -> bool:
    """Publish ``tmp`` as ``final``; False (and ``tmp`` dropped) if ``final`` is already done."""
    _fsync_tree(tmp)
    if (final / DONE_FILE).exists():  # a duplicate run finished first (Dask may rerun a task)
        shutil.rmtree(tmp, ignore_errors=True)
        return False
    if final.exists():
        # Moved aside under a debris name rather than deleted in place, so a crash here leaves
        # nothing that looks like a job directory.
        aside = final.with_name(f".{final.name}{TMP_TAG}{STALE_TAG}{uuid.uuid4().hex[:8]}")
        os.replace(final, aside)
        shutil.rmtree(aside, ignore_errors=True)
    os.replace(tmp, final)
    _fsync_path(final.parent)
    return True


def commit_failure(out: Path, job_id: str, error: dict, tmp: Path | None = None) -> bool:
    """Publish a failed run: its partial outputs (``tmp``, if any), then FAILED.json.

    False, and nothing written, if the job turns out to be done after all.
    """
    final = out / JOBS_DIR / job_id
    if tmp is not None:
        if not _commit(tmp, final):
            return False
    elif (final / DONE_FILE).exists():
        return False
    else:
        final.mkdir(exist_ok=True)
    atomic_write(final / FAILED_FILE, _json_bytes({"job_id": job_id, **error}))
    return True


def _finished_record(job_id: str, final: Path) -> dict:
    return {"job_id": job_id, "status": DONE, "result": _read_json(final / RESULT_FILE)}


def _run_in(tmp: Path, config: dict, job_fn: str) -> dict:
    (tmp / CONFIG_FILE).write_bytes(_json_bytes(config))
    result = resolve_job_fn(job_fn)(config, tmp)
    if not isinstance(result, Mapping):
        raise TypeError(f"job function {job_fn!r} returned {type(result).__name__}, not a dict")
    result = dict(result)
    (tmp / RESULT_FILE).write_bytes(_json_bytes(result))
    return result


def execute_job(job_id: str, config: dict, out: str, job_fn: str) -> dict:
    """Run one job in this worker process with the tmp-dir/commit protocol; return its record.

    A job's own exception is recorded (FAILED.json) and returned as data, so one bad job never
    stops a sweep; only a lost worker reaches the caller as an exception.
    """
    final = Path(out) / JOBS_DIR / job_id
    if (final / DONE_FILE).exists():
        return _finished_record(job_id, final)
    # The worker's pid in the name tells the sweep which job a dead worker was running.
    tmp = Path(tempfile.mkdtemp(prefix=f".{job_id}{TMP_TAG}{os.getpid()}-", dir=final.parent))
    tmp.chmod(0o755)  # mkdtemp's 0700 would become the committed job directory's mode
    try:
        result = _run_in(tmp, config, job_fn)
    except Exception as exc:  # noqa: BLE001 - any job error is recorded, and the sweep goes on
        error = error_record(exc)
        if not commit_failure(Path(out), job_id, error, tmp):
            return _finished_record(job_id, final)
        return {"job_id": job_id, "status": FAILED, "error": error}
    if not _commit(tmp, final):
        return _finished_record(job_id, final)
    atomic_write(final / DONE_FILE, b"")
    return {"job_id": job_id, "status": DONE, "result": result}


def collect(out: str | Path) -> dict[str, dict]:
    """The results of the finished jobs under ``out`` (those with a DONE marker), by job id."""
    jobs_dir = Path(out) / JOBS_DIR
    if not jobs_dir.is_dir():
        return {}
    return {
        d.name: _read_json(d / RESULT_FILE)
        for d in sorted(jobs_dir.iterdir())
        if not d.name.startswith(".") and (d / DONE_FILE).is_file()
    }


def uncommitted_runs(jobs_dir: Path) -> dict[str, list[tuple[Path, int]]]:
    """Temporary dirs of runs begun and never committed, with their worker's pid, by job id."""
    runs: dict[str, list[tuple[Path, int]]] = {}
    for entry in sorted(jobs_dir.iterdir()):
        match = _RUN_DIR.fullmatch(entry.name)
        if match and entry.is_dir() and not entry.is_symlink():
            runs.setdefault(match["job_id"], []).append((entry, int(match["pid"])))
    return runs


def set_aside(jobs_dir: Path, job_id: str) -> list[Path]:
    """Directories a commit of ``job_id`` moved aside and was killed before it removed."""
    return [entry for entry in sorted(jobs_dir.iterdir())
            if (match := _ASIDE_DIR.fullmatch(entry.name)) and match["job_id"] == job_id]
