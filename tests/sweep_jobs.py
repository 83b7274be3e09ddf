"""Job functions for tests/test_sweep.py, importable by worker processes.

They are deterministic in their config, so every backend must produce the same bytes. The
environment, which reaches every worker, controls what the configs must not: how long a job
sleeps, a file that counts executions, and whether jobs marked ``fail`` raise (or crash).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

JOB_FN = "sweep_jobs:fast_job"
SLEEP_ENV = "CLBL_SWEEP_TEST_SLEEP"
COUNTER_ENV = "CLBL_SWEEP_TEST_COUNTER"
BREAK_ENV = "CLBL_SWEEP_TEST_BREAK"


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
    if config.get("fail") and os.environ.get(BREAK_ENV) == "crash":
        os._exit(3)  # the worker process dies, as on a segfault in a driver
    if config.get("fail") and os.environ.get(BREAK_ENV):
        raise ValueError(f"job x={x} broke on purpose")
    return {"x": x, "sum": sum(values), "mean": sum(values) / n, "max": max(values)}
