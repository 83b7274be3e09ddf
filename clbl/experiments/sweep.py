"""Sweeps: many experiment jobs, run locally or on Dask, resumable and crash-safe.

A sweep is a list of ``(job_id, config)`` pairs. A *job function*, named by a dotted path
``"module:function"`` with signature ``fn(config, workdir) -> dict``, runs each job in a worker
process: a spawn-context process pool by default, or the workers of a Dask distributed cluster.
Only configs and results cross process boundaries, because OpenCL contexts cannot; each worker
builds its own context the first time a job needs one.

The on-disk protocol under ``OUT/jobs/``, carried out by the worker so that a crash at any
instant leaves either a committed job or debris that the next start removes:

1. the job runs in a fresh ``.<job_id>.tmp-<random>/``, which receives ``config.json``, then
   the job's outputs, then ``result.json``; everything is fsynced;
2. commit: a stale ``<job_id>/`` (one without ``DONE``) is moved aside, then the temporary
   directory is ``os.replace``-d onto ``<job_id>/``;
3. completion is marked last by atomically creating ``<job_id>/DONE``.

A job is finished iff ``DONE`` exists. A failing job is committed the same way, with its
partial outputs, but receives ``FAILED.json`` (error type, message, traceback) instead of
``DONE``; running the sweep again retries it. ``OUT/sweep.json`` summarizes every job and is
rewritten atomically after each completion. One sweep at a time may run in an ``OUT``; Dask
workers must see ``OUT`` at the same path (a shared filesystem).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import importlib
import json
import multiprocessing
import os
import re
import shutil
import signal
import tempfile
import traceback
import uuid
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # pragma: no cover - non-POSIX: no lock, the protocol still holds
    fcntl = None

DEFAULT_JOB_FN = "clbl.experiments.run:run_job"

JOBS_DIR = "jobs"
CONFIG_FILE = "config.json"
RESULT_FILE = "result.json"
DONE_FILE = "DONE"
FAILED_FILE = "FAILED.json"
SUMMARY_FILE = "sweep.json"
LOCK_FILE = ".sweep.lock"
TMP_TAG = ".tmp-"
SUMMARY_VERSION = 1
CONNECT_TIMEOUT_S = 30.0

DONE, SKIPPED, FAILED, CANCELLED, PENDING = "done", "skipped", "failed", "cancelled", "pending"

# Job ids name directories: no separators, and never a leading dot, which marks debris.
_JOB_ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+=-]{0,199}")


# --- files ----------------------------------------------------------------------------------

def _json_bytes(obj: Any) -> bytes:
    # Sorted keys and a fixed layout make a job's files byte-identical across runs and backends.
    return (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode()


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
        aside = final.with_name(f".{final.name}{TMP_TAG}stale-{uuid.uuid4().hex[:8]}")
        os.replace(final, aside)
        shutil.rmtree(aside, ignore_errors=True)
    os.replace(tmp, final)
    _fsync_path(final.parent)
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
    tmp = Path(tempfile.mkdtemp(prefix=f".{job_id}{TMP_TAG}", dir=final.parent))
    tmp.chmod(0o755)  # mkdtemp's 0700 would become the committed job directory's mode
    try:
        result = _run_in(tmp, config, job_fn)
    except Exception as exc:  # noqa: BLE001 - any job error is recorded, and the sweep goes on
        error = error_record(exc)
        if not _commit(tmp, final):
            return _finished_record(job_id, final)
        atomic_write(final / FAILED_FILE, _json_bytes({"job_id": job_id, **error}))
        return {"job_id": job_id, "status": FAILED, "error": error}
    if not _commit(tmp, final):
        return _finished_record(job_id, final)
    atomic_write(final / DONE_FILE, b"")
    return {"job_id": job_id, "status": DONE, "result": result}


# --- summary --------------------------------------------------------------------------------

@dataclass(frozen=True)
class JobStatus:
    """One job's standing: done (this run), skipped (finished before), failed, cancelled, pending."""

    job_id: str
    status: str
    config: dict
    result: dict | None = None
    error: dict | None = None


@dataclass
class SweepSummary:
    """The outcome of ``run_sweep``: every job's status, in the order the jobs were given."""

    out: Path
    job_fn: str
    jobs: dict[str, JobStatus]

    def count(self, status: str) -> int:
        return sum(1 for job in self.jobs.values() if job.status == status)

    @property
    def done(self) -> int:
        """Jobs that finished in this run."""
        return self.count(DONE)

    @property
    def skipped(self) -> int:
        """Jobs found finished, not run again."""
        return self.count(SKIPPED)

    @property
    def failed(self) -> int:
        return self.count(FAILED)

    @property
    def cancelled(self) -> int:
        return self.count(CANCELLED)

    @property
    def results(self) -> dict[str, dict]:
        """Results of the finished jobs, whether computed now or before."""
        return {job.job_id: job.result for job in self.jobs.values() if job.status in (DONE, SKIPPED)}

    def to_json(self) -> dict:
        statuses = (DONE, SKIPPED, FAILED, CANCELLED, PENDING)
        return {
            "version": SUMMARY_VERSION,
            "job_fn": self.job_fn,
            "counts": {status: self.count(status) for status in statuses},
            "jobs": [dataclasses.asdict(job) for job in self.jobs.values()],
        }

    def write(self) -> None:
        atomic_write(self.out / SUMMARY_FILE, _json_bytes(self.to_json()))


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


# --- planning -------------------------------------------------------------------------------

def _normalize_jobs(jobs: Iterable[tuple[str, Mapping]] | Mapping[str, Mapping]) -> dict[str, dict]:
    items = jobs.items() if isinstance(jobs, Mapping) else jobs
    normalized: dict[str, dict] = {}
    for job_id, config in items:
        if not isinstance(job_id, str) or not _JOB_ID.fullmatch(job_id):
            raise ValueError(f"bad job id {job_id!r}: use letters, digits and _.+=- "
                             "(not leading), at most 200 characters")
        if job_id in normalized:
            raise ValueError(f"duplicate job id {job_id!r}")
        try:  # round-trip, so a worker sees exactly what config.json holds
            normalized[job_id] = json.loads(json.dumps(config))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"config of job {job_id!r} is not JSON-able: {exc}") from exc
        if not isinstance(normalized[job_id], dict):
            raise TypeError(f"config of job {job_id!r} must be a dict, got {type(config).__name__}")
    return normalized


def _initial_status(out: Path, job_id: str, config: dict, retry_failed: bool) -> JobStatus:
    final = out / JOBS_DIR / job_id
    if (final / DONE_FILE).exists():
        if _read_json(final / CONFIG_FILE) != config:
            # Reusing the old result would silently answer a different question.
            raise ValueError(f"job {job_id!r} finished in {out} with a different config; "
                             f"give it a new id or delete {final}")
        return JobStatus(job_id, SKIPPED, config, result=_read_json(final / RESULT_FILE))
    if not retry_failed and (final / FAILED_FILE).exists():
        return JobStatus(job_id, FAILED, config, error=_read_json(final / FAILED_FILE))
    return JobStatus(job_id, PENDING, config)


@contextlib.contextmanager
def _sweep_lock(out: Path) -> Iterator[None]:
    """Exclusive lock on OUT: a second sweep would delete the first one's temporary dirs."""
    with open(out / LOCK_FILE, "a") as f:
        if fcntl is not None:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise RuntimeError(f"another sweep is running in {out}") from None
        yield


# --- backends -------------------------------------------------------------------------------

def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group; the parent alone decides what stops.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _LocalBackend:
    """A spawn-context process pool: fork would copy the parent's OpenCL/ICD state."""

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.slots = workers
        self._pool = cf.ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_ignore_sigint)

    def submit(self, fn: Callable, *args: Any) -> cf.Future:
        return self._pool.submit(fn, *args)

    def as_completed(self, futures: list) -> Iterator:
        return cf.as_completed(futures)

    def abort(self, futures: list) -> None:
        for future in futures:
            future.cancel()
        # Running jobs are stopped, not awaited: they leave only temporary dirs.
        terminate = getattr(self._pool, "terminate_workers", None)  # Python >= 3.14
        if terminate is not None:
            terminate()
            return
        for process in list(getattr(self._pool, "_processes", {}).values()):
            process.terminate()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class _DaskBackend:
    """A Dask distributed cluster, given by address, Client, or cluster object."""

    def __init__(self, scheduler: Any):
        import distributed

        self._as_completed = distributed.as_completed
        self._owned = True  # a client made here is closed here; one given to us stays open
        if isinstance(scheduler, str):
            self.client = distributed.Client(
                scheduler, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        elif hasattr(scheduler, "submit"):
            self.client, self._owned = scheduler, False
        elif hasattr(scheduler, "scheduler_address"):
            self.client = distributed.Client(scheduler, set_as_default=False)
        else:
            raise TypeError("scheduler must be an address, a distributed.Client or a cluster, "
                            f"got {type(scheduler).__name__}")
        self.slots = max(1, sum(self.client.nthreads().values()))

    def submit(self, fn: Callable, *args: Any) -> Any:
        key = f"clbl-sweep-{args[0]}-{uuid.uuid4().hex[:8]}"
        return self.client.submit(fn, *args, key=key, pure=False)

    def as_completed(self, futures: list) -> Iterator:
        # Without an explicit loop, as_completed looks for a default client we never set.
        return iter(self._as_completed(futures, loop=self.client.loop))

    def abort(self, futures: list) -> None:
        # Tasks already running on Dask workers cannot be interrupted; they commit or not.
        self.client.cancel(futures)

    def close(self) -> None:
        if self._owned:
            self.client.close()


@contextlib.contextmanager
def _backend(scheduler: Any, workers: int) -> Iterator[_LocalBackend | _DaskBackend]:
    backend = _LocalBackend(workers) if scheduler is None else _DaskBackend(scheduler)
    try:
        yield backend
    finally:
        backend.close()


# --- progress -------------------------------------------------------------------------------

@contextlib.contextmanager
def _progress(enabled: bool, summary: SweepSummary) -> Iterator[Callable[[int], None]]:
    """A rich progress bar (finished, running and failed jobs) on stderr, or nothing."""
    if not enabled:
        yield lambda running: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                   TextColumn("running {task.fields[running]}"),
                   TextColumn("failed {task.fields[failed]}"), TimeElapsedColumn(),
                   console=Console(stderr=True))
    task = bar.add_task("sweep", total=len(summary.jobs), running=0, failed=0)

    def update(running: int) -> None:
        bar.update(task, completed=summary.done + summary.skipped, running=running,
                   failed=summary.failed)

    with bar:
        yield update


# --- the driver -----------------------------------------------------------------------------

def _status_after_loss(status: JobStatus, out: Path, exc: BaseException) -> JobStatus:
    """The job's worker was lost (pool broken, Dask KilledWorker): record it as failed."""
    final = out / JOBS_DIR / status.job_id
    if (final / DONE_FILE).exists():  # it committed before its worker went
        return dataclasses.replace(status, status=DONE, result=_read_json(final / RESULT_FILE))
    error = error_record(exc)
    final.mkdir(exist_ok=True)
    atomic_write(final / FAILED_FILE, _json_bytes({"job_id": status.job_id, **error}))
    return dataclasses.replace(status, status=FAILED, error=error)


def _outcome(future: Any, status: JobStatus, out: Path) -> JobStatus:
    try:
        record = future.result()
    except Exception as exc:  # noqa: BLE001 - whatever lost the worker, the job is failed
        return _status_after_loss(status, out, exc)
    return dataclasses.replace(status, status=record["status"], result=record.get("result"),
                               error=record.get("error"))


def _cancelled(status: JobStatus, out: Path) -> JobStatus:
    final = out / JOBS_DIR / status.job_id
    if (final / DONE_FILE).exists():  # finished, but its report was still on the way
        return dataclasses.replace(status, status=DONE, result=_read_json(final / RESULT_FILE))
    return dataclasses.replace(status, status=CANCELLED)


def _drive(backend: Any, summary: SweepSummary, pending: list[str],
           progress: Callable[[int], None]) -> None:
    out, jobs = summary.out, summary.jobs
    futures: dict[Any, str] = {}
    try:
        for job_id in pending:
            config = jobs[job_id].config
            futures[backend.submit(execute_job, job_id, config, str(out), summary.job_fn)] = job_id
        progress(min(backend.slots, len(futures)))
        for future in backend.as_completed(list(futures)):
            job_id = futures.pop(future)
            jobs[job_id] = _outcome(future, jobs[job_id], out)
            summary.write()
            progress(min(backend.slots, len(futures)))
    except KeyboardInterrupt:
        backend.abort(list(futures))
        for job_id in pending:
            if jobs[job_id].status == PENDING:
                jobs[job_id] = _cancelled(jobs[job_id], out)
        summary.write()
        raise


def run_sweep(
    jobs: Iterable[tuple[str, Mapping]] | Mapping[str, Mapping],
    out: str | Path,
    job_fn: str = DEFAULT_JOB_FN,
    workers: int = 2,
    scheduler: Any = None,
    progress: bool = True,
    *,
    retry_failed: bool = True,
) -> SweepSummary:
    """Run the jobs not yet finished under ``out``; return every job's status.

    ``scheduler`` is None for a local pool of ``workers`` processes, or a Dask scheduler
    address (``"tcp://127.0.0.1:8786"``), ``distributed.Client`` or cluster object, whose
    workers then set the parallelism. Failed jobs run again unless ``retry_failed`` is false.
    Ctrl-C cancels pending jobs, stops running local ones, writes sweep.json and re-raises;
    finished jobs stay.
    """
    normalized = _normalize_jobs(jobs)
    _split_job_fn(job_fn)
    out = Path(out).resolve()
    (out / JOBS_DIR).mkdir(parents=True, exist_ok=True)
    with _sweep_lock(out):
        _remove_debris(out)
        statuses = {job_id: _initial_status(out, job_id, config, retry_failed)
                    for job_id, config in normalized.items()}
        summary = SweepSummary(out, job_fn, statuses)
        summary.write()
        pending = [job_id for job_id, s in statuses.items() if s.status == PENDING]
        if pending:
            with _backend(scheduler, workers) as backend, _progress(progress, summary) as bar:
                _drive(backend, summary, pending, bar)
        return summary
