"""Ctrl-C in long commands: every phase of a run ends, when interrupted, in a result
written and marked ``"interrupted": true``, and the command exits with EXIT_INTERRUPTED.

Phases announce themselves with :func:`checkpoint`, which does nothing unless the
environment variable ``CLBL_TEST_PAUSE`` is ``PHASE[,PHASE...]:FILE``: the first checkpoint
of each phase named then writes the phase's name to FILE and sleeps (at most PAUSE_S), so
that a test can send SIGINT while the run is in a known phase.  It is the only hook, and
only tests set it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path

EXIT_INTERRUPTED = 130  # 128 + SIGINT, what shells report for a process Ctrl-C stopped
PAUSE_ENV = "CLBL_TEST_PAUSE"
PAUSE_S = 60.0

# The phases a run goes through, in order (the names of checkpoints), in words.
PHASES = {
    "start": "loading the shader",
    "search": "the search",
    "reference": "rendering the fitting reference",
    "ga": "the genetic search",
    "screen": "screening the best genomes",
    "fit": "fitting widths",
    "evaluate": "the final evaluation",
    "export": "writing the outputs",
    "motion": "rendering the camera paths",
    "report": "writing the report",
}

_paused: set[str] = set()  # phases this process has paused at once already (tests only)


def checkpoint(phase: str) -> None:
    """Mark the start of (a step of) ``phase``; see the module docstring for the test hook."""
    want, _, path = os.environ.get(PAUSE_ENV, "").partition(":")
    if phase not in want.split(",") or not path or phase in _paused:
        return
    _paused.add(phase)
    Path(path).write_text(phase)
    deadline = time.monotonic() + PAUSE_S
    while time.monotonic() < deadline:  # a SIGINT lands here as KeyboardInterrupt
        time.sleep(0.01)


def reclaim_sigint() -> None:
    """Install Python's Ctrl-C handler again at the C level: creating a PoCL context installs
    LLVM's handler for SIGINT in its place (a sigaction read shows it), which passes a SIGINT on
    to the handler it replaced only after its own clean-up; with this, Python's is the one that
    runs (the main thread only).  What kept Ctrl-C from stopping a render was the wait inside
    OpenCL (clbl.render.wait)."""
    if threading.current_thread() is not threading.main_thread():
        return
    current = signal.getsignal(signal.SIGINT)
    if current is not None:  # (None: a handler not installed from Python, left as it is)
        signal.signal(signal.SIGINT, current)


@contextlib.contextmanager
def sigint_ignored() -> Iterator[None]:
    """Ignore Ctrl-C while the marked result is written: a second one must not stop
    the write that records the first (the main thread only; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
