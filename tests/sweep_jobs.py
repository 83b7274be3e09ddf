"""Job functions for tests/test_sweep.py, importable by worker processes.

They are deterministic in their config, so every backend must produce the same bytes. The
environment, which reaches every worker, controls what the configs must not: how long a job
sleeps, a file that counts executions, and whether jobs marked ``fail`` raise or kill their
worker process (``BREAK_ENV``: see ``_break``).
"""

from __future__ import annotations

import os
import resource
import signal
import threading
import time
from pathlib import Path

JOB_FN = "sweep_jobs:fast_job"
SLEEP_ENV = "CLBL_SWEEP_TEST_SLEEP"
COUNTER_ENV = "CLBL_SWEEP_TEST_COUNTER"
BREAK_ENV = "CLBL_SWEEP_TEST_BREAK"
ONCE_ENV = "CLBL_SWEEP_TEST_ONCE"  # for BREAK_ENV=crash-once: a file that exists after the crash


def jobs(n: int = 8, fail: tuple[int, ...] = ()) -> list[tuple[str, dict]]:
    """The test sweep: job ``j00i`` has ``x = i``; those in ``fail`` are marked to fail."""
    return [(f"j{i:03d}", {"x": i, "n": 12, **({"fail": True} if i in fail else {})})
            for i in range(n)]


def _count(x: int) -> None:
    path = os.environ.get(COUNTER_ENV)
    if path:  # one O_APPEND write per job: lines from concurrent workers never interleave
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{x}\n".encode())
        finally:
            os.close(fd)


def fast_job(config: dict, workdir: Path) -> dict:
    """Sleep a little, write two output files, return numbers computed from the config."""
    x, n = config["x"], config["n"]
    _count(x)
    time.sleep(float(os.environ.get(SLEEP_ENV, "0.02")))
    values = [x * i + i * i for i in range(n)]
    (workdir / "values.txt").write_text("".join(f"{v}\n" for v in values))
    (workdir / "sub").mkdir()
    (workdir / "sub" / "blob.bin").write_bytes(bytes((x * i + 7) % 256 for i in range(256)))
    result = {"x": x, "sum": sum(values), "mean": sum(values) / n, "max": max(values)}
    if config.get("fail"):
        _break(os.environ.get(BREAK_ENV, ""), x, workdir)
        if os.environ.get(BREAK_ENV) == "die-after-done":
            result["mean"] = _SlowToPickle(result["mean"])
    return result


class _SlowToPickle(float):
    """A float whose pickling, on the way back to the sweep, outlasts its worker."""

    def __reduce__(self):
        time.sleep(10)
        return float, (float(self),)


def _die_after_done(done: Path) -> None:
    while not done.exists():
        time.sleep(0.001)
    os._exit(5)


def _break(how: str, x: int, workdir: Path) -> None:
    """Fail as ``how`` says: raise; or kill the worker process, always or on the first run."""
    if how == "crash-once":
        try:  # O_EXCL: exactly one run ever creates the file, and that run crashes
            os.close(os.open(os.environ[ONCE_ENV], os.O_WRONLY | os.O_CREAT | os.O_EXCL))
        except FileExistsError:
            return
        how = "crash"
    if how == "crash":
        os._exit(3)  # the worker process dies, as on a segfault in a driver
    if how == "segv":
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # no core file
        os.kill(os.getpid(), signal.SIGSEGV)
    if how == "sigterm":  # the signal the pool itself sends: no telling who died first
        os.kill(os.getpid(), signal.SIGTERM)
    if how == "die-mid-commit":  # what a worker killed inside the commit leaves: the job's
        # earlier directory moved aside and half removed, and this run's never published
        aside = workdir.parent / f".j{x:03d}.tmp-stale-0123abcd"
        aside.mkdir()
        (aside / "values.txt").write_text("from an earlier run\n")
        os._exit(3)
    if how == "die-after-done":  # the worker dies after DONE, before the result is sent
        done = workdir.parent / f"j{x:03d}" / "DONE"
        threading.Thread(target=_die_after_done, args=(done,), daemon=True).start()
        return
    if how:
        raise ValueError(f"job x={x} broke on purpose")
