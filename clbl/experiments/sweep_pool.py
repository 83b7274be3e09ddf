"""Where sweep jobs run: a local process pool that survives its workers' deaths, or Dask.

Part of :mod:`clbl.experiments.sweep`. A backend's ``run(configs, out, job_fn, notify)`` runs
every job through :func:`~clbl.experiments.sweep_store.execute_job` and yields ``(job_id,
record)`` as each finishes, the record being ``execute_job``'s dict or, for a job whose worker
was lost beyond recovery, the exception that says so; ``notify()`` is called whenever the
number of jobs in flight (``running``) has grown.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import multiprocessing
import os
import shutil
import signal
import re
import sys
import threading
import time
import uuid
from collections.abc import Callable, Generator, Iterator, Mapping
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

from clbl.experiments.sweep_store import (
    DONE_FILE,
    FAILED,
    JOBS_DIR,
    _finished_record,
    commit_failure,
    error_record,
    execute_job,
    set_aside,
    uncommitted_runs,
)

CONNECT_TIMEOUT_S = 30.0
# A Dask scheduler's address: [tcp|tls|ws|wss|ucx://]HOST:PORT
_ADDRESS = re.compile(r"(?:(?:tcp|tls|ws|wss|ucx)://)?(?:\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):"
                      r"([0-9]{1,5})")


class SweepError(ValueError):
    """A sweep that cannot run as asked (a finished job's config changed, another sweep
    holds OUT, no scheduler at the address); the message is one line that says what to do."""

# A job charged with this many pool crashes is recorded as failed instead of run again.
MAX_WORKER_CRASHES = 2

Record = dict | BaseException


class WorkerDied(RuntimeError):
    """A job's worker process died abruptly (segfault, OOM kill, ``os._exit``), too often."""


_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>
_ORPHAN_POLL_S = 0.5


def _worker_init(parent: int) -> None:
    """A local worker's start: Ctrl-C is the parent's to handle, and the worker dies
    with the parent, which could otherwise be killed (SIGKILL) leaving the worker
    waiting forever on its queue, and the resource tracker on the worker."""
    # Ctrl-C reaches the whole process group; the parent alone decides what stops.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if not _die_with_parent():
        threading.Thread(target=_watch_parent, args=(parent,), daemon=True,
                         name="clbl-parent-watch").start()
    if os.getppid() != parent:  # the parent died before the line above took effect
        os._exit(1)


def _die_with_parent() -> bool:
    """Ask Linux to SIGKILL this process when its parent dies; False where it cannot."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_ORPHAN_POLL_S)
    os._exit(1)


def describe_exit(code: int | None) -> str:
    """A worker's exit code in words: ``killed by SIGSEGV``, ``exit code 3``."""
    if code is None:
        return "exit status unknown"
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


def _died_by_itself(code: int | None) -> bool:
    # When one worker dies the pool SIGTERMs the others; any other ending was the worker's own.
    return code is not None and code != -signal.SIGTERM


def blame(running: Mapping[str, set[int]], exitcodes: Mapping[int, int | None],
          lost: list[str]) -> set[str]:
    """The jobs charged with one crash of the pool.

    ``running``: the lost jobs that had begun (they left a temporary dir), with their workers'
    pids; ``exitcodes``: every worker's exit code by pid; ``lost``: the jobs that were
    submitted and whose results the crash took. A job whose worker died by itself is charged;
    if no running job's worker did (killed with SIGTERM from outside, or died between jobs),
    every running job is; if none had begun, every lost job is. So each crash charges at least
    one job, and with ``MAX_WORKER_CRASHES`` a sweep of n jobs survives at most 2n crashes.
    """
    died = {pid for pid, code in exitcodes.items() if _died_by_itself(code)}
    return {job for job, pids in running.items() if pids & died} or set(running) or set(lost)


def _crash_note(pids: set[int], exitcodes: Mapping[int, int | None]) -> tuple[str, int | None]:
    """What is known of one crash, from the side of a job that was running on ``pids``."""
    own = sorted(pid for pid in pids if _died_by_itself(exitcodes.get(pid)))
    if own:
        return f"pid {own[0]} {describe_exit(exitcodes[own[0]])}", exitcodes[own[0]]
    others = [f"pid {pid} {describe_exit(code)}" for pid, code in sorted(exitcodes.items())
              if _died_by_itself(code)]
    return ("its worker's exit status unknown" + (f", {', '.join(others)}" if others else ""),
            None)


class _LocalBackend:
    """A spawn-context process pool (fork would copy the parent's OpenCL/ICD state).

    A worker that dies abruptly breaks a ``ProcessPoolExecutor``: every job in it, running or
    queued, is lost. The pool is then shut down (its other workers are terminated), a fresh
    one started, and every lost job submitted again, except those that committed DONE before
    the crash, which count as done. Each crash is charged to the jobs that ``blame`` names:
    exactly the crashed one when its worker's exit code tells it apart. A job charged with
    ``MAX_WORKER_CRASHES`` crashes is committed with its partial outputs and a FAILED.json
    (``WorkerDied``, with its workers' exit codes), and the sweep goes on without it.
    """

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"workers must be at least 1, got {workers}")
        self.slots = workers
        self._pool: cf.ProcessPoolExecutor | None = None
        self._futures: dict[cf.Future, str] = {}

    @property
    def running(self) -> int:
        return min(self.slots, len(self._futures))

    def _start(self, todo: list[str], configs: Mapping[str, dict], out: Path,
               job_fn: str) -> list[str]:
        """A fresh pool with ``todo`` submitted; returns the jobs a broken pool refused."""
        self._pool = cf.ProcessPoolExecutor(
            max_workers=self.slots, mp_context=multiprocessing.get_context("spawn"),
            initializer=_worker_init, initargs=(os.getpid(),))
        self._futures = {}
        for i, job_id in enumerate(todo):
            try:
                future = self._pool.submit(execute_job, job_id, configs[job_id], str(out), job_fn)
            except BrokenProcessPool:  # a worker died already
                return todo[i:]
            self._futures[future] = job_id
        return []

    def run(self, configs: Mapping[str, dict], out: Path, job_fn: str,
            notify: Callable[[], None]) -> Iterator[tuple[str, Record]]:
        charged: dict[str, list[tuple[str, int | None]]] = {}  # per job, its crashes' notes
        todo = list(configs)
        while todo:
            refused = self._start(todo, configs, out, job_fn)
            notify()
            broken = bool(refused)
            if not broken:
                for future in cf.as_completed(list(self._futures)):
                    if isinstance(future.exception(), BrokenProcessPool):
                        broken = True
                        break
                    yield self._futures.pop(future), _record(future)
            if not broken:
                return
            todo = yield from self._recover(todo, refused, charged, out)

    def _recover(self, todo: list[str], refused: list[str],
                 charged: dict[str, list[tuple[str, int | None]]],
                 out: Path) -> Generator[tuple[str, Record], None, list[str]]:
        """After a crash: yield what the lost jobs became; return those to run again."""
        assert self._pool is not None  # (_start made it)
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=True)  # no worker is left to touch OUT after this
        exitcodes = {p.pid: p.exitcode for p in processes}
        submitted, self._futures = self._futures, {}
        lost = set(refused)
        for future, job_id in submitted.items():
            if future.done() and not future.cancelled() and not isinstance(
                    future.exception(), BrokenProcessPool):
                yield job_id, _record(future)  # finished just before the crash
            else:
                lost.add(job_id)
        runs = uncommitted_runs(out / JOBS_DIR)
        running = {job: {pid for _, pid in runs[job]} for job in lost if job in runs}
        blamed = blame(running, exitcodes, [job for job in todo if job in lost - set(refused)]
                       or [job for job in todo if job in lost])
        again: list[str] = []
        for job_id in (job for job in todo if job in lost):
            tmps = [tmp for tmp, _ in runs.get(job_id, [])]
            final = out / JOBS_DIR / job_id
            for aside in set_aside(out / JOBS_DIR, job_id):  # its worker died mid-commit
                _remove(aside)
            if job_id in blamed and not (final / DONE_FILE).exists():
                charged.setdefault(job_id, []).append(
                    _crash_note(running.get(job_id, set()), exitcodes))
                if len(charged[job_id]) >= MAX_WORKER_CRASHES:
                    for tmp in tmps[1:]:
                        _remove(tmp)
                    error = _worker_died(job_id, charged[job_id])
                    if commit_failure(out, job_id, error, tmps[0] if tmps else None):
                        yield job_id, {"job_id": job_id, "status": FAILED, "error": error}
                        continue
            for tmp in tmps:  # debris now; left, it would pass for a run of the next pool
                _remove(tmp)
            if (final / DONE_FILE).exists():  # committed before its worker went
                yield job_id, _finished_record(job_id, final)
            else:
                again.append(job_id)
        return again

    def abort(self) -> None:
        """Stop every job now: running ones leave only temporary dirs, and the pool,
        broken by it, fails the queued ones."""
        if self._pool is None:
            return
        # No future.cancel() here: the pool's own thread then sets the broken pool's error
        # on a cancelled future, and dies with InvalidStateError (Python 3.11).
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        terminate = getattr(self._pool, "terminate_workers", None)  # Python >= 3.14
        if terminate is not None:
            terminate()
        else:
            for process in processes:
                process.terminate()
        for process in processes:  # so that no job is still starting once this returns
            process.join(timeout=10)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


def _record(future: cf.Future) -> Record:
    # exception(), not result(): an exception raised in the job (SystemExit, even
    # KeyboardInterrupt) is the job's record, never mistaken for the sweep's own Ctrl-C.
    exc = future.exception()
    return future.result() if exc is None else exc


def _remove(tmp: Path) -> None:
    shutil.rmtree(tmp, ignore_errors=True)


def _worker_died(job_id: str, notes: list[tuple[str, int | None]]) -> dict:
    message = (f"worker process died while running job {job_id}, {len(notes)} times "
               f"({'; '.join(note for note, _ in notes)}); not retried again in this sweep")
    return {**error_record(WorkerDied(message)), "crashes": len(notes),
            "exitcodes": [code for _, code in notes]}


def scheduler_address(address: str) -> str:
    """``address`` as Dask takes it, or a SweepError: an address of another form (Dask's own
    error was a traceback and a minute's hang in the client's clean-up).  The CLI asks before
    it makes the sweep's folder."""
    target = address.strip()
    match = _ADDRESS.fullmatch(target)
    if match is None or not 0 < int(match[1]) < 65536:
        raise SweepError(f"--scheduler {address!r} is no Dask scheduler address: write "
                         "tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786")
    return target


def _connect(distributed, address: str):
    """A client of the Dask scheduler at ``address``, or a SweepError saying why not: a bad
    address (:func:`scheduler_address`), something there that is no Dask scheduler, nothing
    answering at all within the connection's bounds (a web server on the port kept Dask waiting
    for ever)."""
    target = scheduler_address(address)
    outcome: dict = {}

    def attempt():
        try:
            # what answers must say it is a scheduler before a Client is made: a Client that
            # fails half-built (a host answering garbage) hangs for 10 s in its clean-up and
            # prints a traceback when the process exits
            kind = _identity(target).get("type")
            if kind != "Scheduler":
                raise ConnectionError(f"the server there is a Dask {kind or 'peer'}, not a "
                                      "scheduler")
            outcome["client"] = distributed.Client(target, timeout=CONNECT_TIMEOUT_S,
                                                   set_as_default=False)
        except BaseException as exc:  # noqa: BLE001 - reported below, in the caller's thread
            outcome["error"] = exc

    thread = threading.Thread(target=attempt, name="clbl-dask-connect", daemon=True)
    thread.start()
    thread.join(2 * CONNECT_TIMEOUT_S + 5.0)  # (the identity, then the Client: each bounded)
    if "client" in outcome:
        return outcome["client"]
    why = outcome.get("error")
    if why is None:
        raise SweepError(f"no Dask scheduler answered at {address} within "
                         f"{2 * CONNECT_TIMEOUT_S + 5.0:g} s (is another kind of server "
                         "listening there?)")
    text = str(why).splitlines()[0] if str(why) else "(no message)"
    raise SweepError(f"no Dask scheduler at {address}: {type(why).__name__}: {text}")


def _identity(address: str) -> dict:
    """What the Dask server at ``address`` says it is (its ``identity`` handler), within
    CONNECT_TIMEOUT_S; an exception if nothing there speaks Dask's protocol."""
    import asyncio

    from distributed.core import rpc

    async def ask() -> dict:
        peer = rpc(address, timeout=CONNECT_TIMEOUT_S)
        try:
            return await peer.identity()
        finally:
            await peer.close_rpc()

    info = asyncio.run(asyncio.wait_for(ask(), CONNECT_TIMEOUT_S))
    return info if isinstance(info, dict) else {}


class _DaskBackend:
    """A Dask distributed cluster, given by address, Client, or cluster object.

    Dask itself reschedules the tasks of a lost worker (and gives up with ``KilledWorker``).
    """

    def __init__(self, scheduler: Any):
        import distributed

        self._as_completed = distributed.as_completed
        self._owned = True  # a client made here is closed here; one given to us stays open
        self._futures: dict[Any, str] = {}
        if isinstance(scheduler, str):
            self.client = _connect(distributed, scheduler)
        elif hasattr(scheduler, "submit"):
            self.client, self._owned = scheduler, False
        elif hasattr(scheduler, "scheduler_address"):
            self.client = distributed.Client(scheduler, set_as_default=False)
        else:
            raise TypeError("scheduler must be an address, a distributed.Client or a cluster, "
                            f"got {type(scheduler).__name__}")
        self.slots = max(1, sum(self.client.nthreads().values()))

    @property
    def running(self) -> int:
        return min(self.slots, len(self._futures))

    def run(self, configs: Mapping[str, dict], out: Path, job_fn: str,
            notify: Callable[[], None]) -> Iterator[tuple[str, Record]]:
        for job_id, config in configs.items():
            key = f"clbl-sweep-{job_id}-{uuid.uuid4().hex[:8]}"
            future = self.client.submit(execute_job, job_id, config, str(out), job_fn,
                                        key=key, pure=False)
            self._futures[future] = job_id
        notify()
        # Without an explicit loop, as_completed looks for a default client we never set.
        for future in iter(self._as_completed(list(self._futures), loop=self.client.loop)):
            job_id = self._futures.pop(future)
            try:
                record = future.result()
            except Exception as exc:  # noqa: BLE001 - whatever lost the worker, the job failed
                record = exc
            yield job_id, record

    def abort(self) -> None:
        # Tasks already running on Dask workers cannot be interrupted; they commit or not.
        self.client.cancel(list(self._futures))

    def close(self) -> None:
        if self._owned:
            self.client.close()
