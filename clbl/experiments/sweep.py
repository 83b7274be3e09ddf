"""Sweeps: many experiment jobs, run locally or on Dask, resumable and crash-safe.

A sweep is a list of ``(job_id, config)`` pairs. A *job function*, named by a dotted path
``"module:function"`` with signature ``fn(config, workdir) -> dict``, runs each job in a worker
process: a spawn-context process pool by default, or the workers of a Dask distributed cluster.
Only configs and results cross process boundaries, because OpenCL contexts cannot; each worker
builds its own context the first time a job needs one.

The on-disk protocol under ``OUT/jobs/``, carried out by the worker so that a crash at any
instant leaves either a committed job or debris that the next start removes:

1. the job runs in a fresh ``.<job_id>.tmp-<worker pid>-<random>/``, which receives
   ``config.json``, then the job's outputs, then ``result.json``; everything is fsynced;
2. commit: a stale ``<job_id>/`` (one without ``DONE``) is moved aside, then the temporary
   directory is ``os.replace``-d onto ``<job_id>/``;
3. completion is marked last by atomically creating ``<job_id>/DONE``.

A job is finished iff ``DONE`` exists. A failing job is committed the same way, with its
partial outputs, but receives ``FAILED.json`` (error type, message, traceback) instead of
``DONE``; running the sweep again retries it. ``OUT/sweep.json`` summarizes every job; it is
written atomically when the sweep starts and when it ends (or is interrupted), never per job,
which would cost a sweep of n jobs n² of writing: meanwhile each outcome is appended as one
line to ``OUT/events.jsonl`` (emptied when the next run's sweep.json holds them). One sweep at a time may run in an ``OUT``; Dask workers must see
``OUT`` at the same path (a shared filesystem).

Ctrl-C stops the running jobs (their status is ``interrupted``) and cancels the others; the
finished ones stay. Local workers die with the sweep process, even by SIGKILL (see
``sweep_pool``), so nothing is left running on a dead sweep's behalf.

A worker that dies abruptly (a segfault in an OpenCL kernel, the OOM killer, ``os._exit``)
costs only the job it was running. Dask reschedules a lost worker's tasks itself. The local
pool breaks as a whole, so it is replaced by a fresh one, and every job it lost is submitted
again unless it had committed DONE (then it counts as done). Each crash is charged to the job
whose worker died, told apart by its exit code (the pool SIGTERMs the others) and by the
worker pid in its temporary dir's name; failing that, to every job that was running. A job
charged with ``MAX_WORKER_CRASHES`` (2) crashes is committed failed, with its partial outputs
and a FAILED.json of type ``WorkerDied`` giving its workers' exit codes or signals, and the
sweep goes on. Every crash charges some job, so a sweep of n jobs restarts its pool at most
2n times.

The protocol and the worker side live in ``sweep_store``, the backends in ``sweep_pool``;
this module plans, drives and summarizes, and re-exports the public names of both.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from clbl.experiments.sweep_pool import (
    CONNECT_TIMEOUT_S,
    MAX_WORKER_CRASHES,
    SweepError,
    WorkerDied,
    _DaskBackend,
    _LocalBackend,
)
from clbl.experiments.sweep_store import (
    CANCELLED,
    CONFIG_FILE,
    DONE,
    DONE_FILE,
    EVENTS_FILE,
    FAILED,
    FAILED_FILE,
    INTERRUPTED,
    JOBS_DIR,
    LOCK_FILE,
    PENDING,
    RESULT_FILE,
    SKIPPED,
    SUMMARY_FILE,
    TMP_TAG,
    _fsync_path,
    _json_bytes,
    _read_json,
    _remove_debris,
    _split_job_fn,
    atomic_write,
    collect,
    commit_failure,
    error_record,
    execute_job,
    resolve_job_fn,
    uncommitted_runs,
)
from clbl.interrupt import sigint_ignored

try:
    import fcntl
except ImportError:  # pragma: no cover - non-POSIX: no lock, the protocol still holds
    fcntl = None  # type: ignore[assignment]

__all__ = [
    "CANCELLED", "CONFIG_FILE", "CONNECT_TIMEOUT_S", "DEFAULT_JOB_FN", "DONE", "DONE_FILE",
    "EVENTS_FILE", "FAILED", "FAILED_FILE", "INTERRUPTED", "JOBS_DIR", "LOCK_FILE",
    "MAX_WORKER_CRASHES", "PENDING", "RESULT_FILE", "SKIPPED", "SUMMARY_FILE", "SUMMARY_VERSION",
    "TMP_TAG", "JobStatus", "SweepError", "SweepSummary", "WorkerDied", "atomic_write", "collect",
    "error_record", "execute_job", "interrupted_message", "resolve_job_fn", "run_sweep",
]

DEFAULT_JOB_FN = "clbl.experiments.run:run_job"
SUMMARY_VERSION = 1

# Job ids name directories: no separators, and never a leading dot, which marks debris.
_JOB_ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.+=-]{0,199}")


# --- summary --------------------------------------------------------------------------------

@dataclass(frozen=True)
class JobStatus:
    """One job's standing: done (this run), skipped (finished before), failed, interrupted
    (running at Ctrl-C), cancelled (not started), pending."""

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
    def interrupted(self) -> int:
        return self.count(INTERRUPTED)

    @property
    def results(self) -> dict[str, dict]:
        """Results of the finished jobs, whether computed now or before."""
        return {job.job_id: job.result for job in self.jobs.values()
                if job.status in (DONE, SKIPPED) and job.result is not None}

    def to_json(self) -> dict:
        statuses = (DONE, SKIPPED, FAILED, INTERRUPTED, CANCELLED, PENDING)
        return {
            "version": SUMMARY_VERSION,
            "job_fn": self.job_fn,
            "counts": {status: self.count(status) for status in statuses},
            "jobs": [dataclasses.asdict(job) for job in self.jobs.values()],
        }

    def write(self) -> None:
        atomic_write(self.out / SUMMARY_FILE, _json_bytes(self.to_json()))

    def record(self, status: JobStatus) -> None:
        """Note one job's outcome: in memory, and a line appended to events.jsonl."""
        self.jobs[status.job_id] = status
        line = json.dumps({"job_id": status.job_id, "status": status.status}) + "\n"
        with open(self.out / EVENTS_FILE, "a") as f:  # one write: lines never interleave
            f.write(line)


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


def _initial_status(out: Path, job_id: str, config: dict, retry_failed: bool,
                    rerun_changed: bool = False) -> JobStatus:
    final = out / JOBS_DIR / job_id
    if (final / DONE_FILE).exists():
        if _read_json(final / CONFIG_FILE) != config:
            # Reusing the old result would silently answer a different question.
            if not rerun_changed:
                raise SweepError(f"job {job_id!r} finished in {out} with a different config; "
                                 f"rerun it (--rerun-changed), give it a new id or delete "
                                 f"{final}")
            # Unmarked first: until the new run commits, the old directory is a stale one,
            # which the commit moves aside (a crash in between reruns the job again).
            (final / DONE_FILE).unlink()
            _fsync_path(final)
            return JobStatus(job_id, PENDING, config)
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
                raise SweepError(f"another sweep is running in {out} (it holds {LOCK_FILE}); "
                                 "wait for it or give another output directory") from None
        yield


# --- backends (in sweep_pool) ------------------------------------------------------------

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
    """The job's worker was lost for good (Dask KilledWorker, ...): record it as failed."""
    final = out / JOBS_DIR / status.job_id
    error = error_record(exc)
    if not commit_failure(out, status.job_id, error):  # it committed before its worker went
        return dataclasses.replace(status, status=DONE, result=_read_json(final / RESULT_FILE))
    return dataclasses.replace(status, status=FAILED, error=error)


def _outcome(record: dict | BaseException, status: JobStatus, out: Path) -> JobStatus:
    if isinstance(record, BaseException):
        return _status_after_loss(status, out, record)
    return dataclasses.replace(status, status=record["status"], result=record.get("result"),
                               error=record.get("error"))


def _stopped(status: JobStatus, out: Path, began: set[str]) -> JobStatus:
    """A job not finished when Ctrl-C came: interrupted if it had begun, else cancelled."""
    final = out / JOBS_DIR / status.job_id
    if (final / DONE_FILE).exists():  # finished, but its report was still on the way
        return dataclasses.replace(status, status=DONE, result=_read_json(final / RESULT_FILE))
    return dataclasses.replace(status, status=INTERRUPTED if status.job_id in began else CANCELLED)


def _drive(backend: Any, summary: SweepSummary, pending: list[str],
           progress: Callable[[int], None]) -> None:
    out, jobs = summary.out, summary.jobs
    configs = {job_id: jobs[job_id].config for job_id in pending}
    try:
        for job_id, record in backend.run(configs, out, summary.job_fn,
                                          lambda: progress(backend.running)):
            summary.record(_outcome(record, jobs[job_id], out))
            progress(backend.running)
    except KeyboardInterrupt:
        with sigint_ignored():  # a second Ctrl-C must not cut the record of the first
            backend.abort()
            began = set(uncommitted_runs(out / JOBS_DIR))  # their temporary dirs remain
            for job_id in pending:
                if jobs[job_id].status == PENDING:
                    summary.record(_stopped(jobs[job_id], out, began))
            summary.write()
        raise
    summary.write()


def interrupted_message(out: str | Path) -> str:
    """What an interrupted sweep left, from its sweep.json, in a line."""
    try:
        saved = _read_json(Path(out) / SUMMARY_FILE)
        counts, jobs = saved["counts"], saved["jobs"]
    except (OSError, ValueError, KeyError, TypeError):
        return "interrupted before any job started"
    stopped = [job["job_id"] for job in jobs if job.get("status") == INTERRUPTED]
    finished = counts.get(DONE, 0) + counts.get(SKIPPED, 0)
    return (f"interrupted: {finished} job(s) finished and kept, "
            f"{len(stopped)} stopped while running ({', '.join(stopped) or 'none'}), "
            f"{counts.get(CANCELLED, 0)} not started; run the sweep again to go on "
            f"(see {Path(out) / SUMMARY_FILE})")


def run_sweep(
    jobs: Iterable[tuple[str, Mapping]] | Mapping[str, Mapping],
    out: str | Path,
    job_fn: str = DEFAULT_JOB_FN,
    workers: int = 2,
    scheduler: Any = None,
    progress: bool = True,
    *,
    retry_failed: bool = True,
    rerun_changed: bool = False,
) -> SweepSummary:
    """Run the jobs not yet finished under ``out``; return every job's status.

    ``scheduler`` is None for a local pool of ``workers`` processes, or a Dask scheduler
    address (``"tcp://127.0.0.1:8786"``), ``distributed.Client`` or cluster object, whose
    workers then set the parallelism. Failed jobs run again unless ``retry_failed`` is false;
    a finished job whose config has changed is a :class:`SweepError`, or with ``rerun_changed``
    run again. Ctrl-C cancels pending jobs, stops running local ones (``interrupted``), writes
    sweep.json and re-raises; finished jobs stay. A local worker's death fails only the job
    it was running, and that after ``MAX_WORKER_CRASHES`` tries (see the module docstring).
    """
    normalized = _normalize_jobs(jobs)
    _split_job_fn(job_fn)
    out = Path(out).resolve()
    (out / JOBS_DIR).mkdir(parents=True, exist_ok=True)
    with _sweep_lock(out):
        _remove_debris(out)
        statuses = {job_id: _initial_status(out, job_id, config, retry_failed, rerun_changed)
                    for job_id, config in normalized.items()}
        summary = SweepSummary(out, job_fn, statuses)
        summary.write()
        # what earlier runs appended is in sweep.json now: events.jsonl holds this run's
        (out / EVENTS_FILE).unlink(missing_ok=True)
        pending = [job_id for job_id, s in statuses.items() if s.status == PENDING]
        if pending:
            with _backend(scheduler, workers) as backend, _progress(progress, summary) as bar:
                _drive(backend, summary, pending, bar)
        return summary
