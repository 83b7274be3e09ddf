"""System tools that tests need (glslangValidator, Chromium): ``make test`` installs them
(scripts/system-deps.sh), so a missing one fails the test, on CI and here alike, never skips."""

from __future__ import annotations

import os
import shutil
import signal


def require_tool(command: str, package: str, why: str) -> str:
    """The path of ``command``, or a pytest failure naming the package that provides it."""
    path = shutil.which(command)
    if path is None:
        import pytest

        where = "CI" if os.environ.get("CI") == "true" else "this machine"
        pytest.fail(f"{command} is missing on {where}: {why} (sudo apt-get install {package}, "
                    "or make setup)")
    return path


def as_from_a_terminal() -> None:
    """``preexec_fn`` for a process a Ctrl-C test starts: SIGINT deliverable and at its default,
    as a shell starts a command.  In the full suite the clbl processes one xdist worker started
    came up deaf to SIGINT (each sat out the test hook's pause and exited 0) while the worker's
    own handler was untouched (tests/conftest.py checks that): a blocked or ignored SIGINT
    inherited from somewhere in that worker, which these tests are not about."""
    signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT])
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def python_calls(fn) -> tuple[int, object]:
    """(the Python function calls ``fn()`` makes, its result): the work a test bounds or
    compares across sizes instead of seconds, the same on every machine and under any load.
    Threads ``fn`` starts are counted too (the front end runs on one of its own:
    clbl.source.files.on_deep_stack)."""
    import cProfile
    import pstats
    import sys
    import threading

    profiles = [cProfile.Profile()]

    def in_a_new_thread(*_):  # (its first event: from then on, a profile of its own)
        sys.setprofile(None)
        profiles.append(cProfile.Profile())
        profiles[-1].enable()

    threading.setprofile(in_a_new_thread)
    profiles[0].enable()
    try:
        result = fn()
    finally:
        profiles[0].disable()
        threading.setprofile(None)  # (None clears it)
    stats = pstats.Stats(*profiles)
    return stats.total_calls, result  # type: ignore[attr-defined]  # missing from typeshed


def thread_count(pid: int) -> int:
    """The threads of process ``pid`` (0 once it is gone): a clbl command's go past two once
    PoCL is up."""
    from pathlib import Path

    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0
    return int(next(line.split()[1] for line in status.splitlines() if line.startswith("Threads")))


def group_alive(pgid: int) -> bool:
    """Whether any non-zombie process is left in the process group ``pgid`` (PID 1 here may
    not reap)."""
    from pathlib import Path

    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False


def wait_for(predicate, timeout: float, what: str) -> None:
    """Poll ``predicate`` until it holds; TimeoutError naming ``what`` after ``timeout`` s (a
    bound on a hang, not a measure of speed)."""
    import time

    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.02)


#: the long commands Ctrl-C is sent to once OpenCL is up (tests/test_hardening_runs.py's
#: fuzzer, bench/interrupt.py): command -> its arguments (EXPERIMENT and SHADERS stand for
#: what :func:`interrupt_arguments` writes) and the seconds after OpenCL is up within which the
#: fuzzer's Ctrl-C comes (each runs a few seconds past that here, longer on CI)
INTERRUPTED_COMMANDS = {
    "render": (["render", "shaders/noise1.glsl", "--size", "96x96", "--truth-spp", "2048"], 4.0),
    "bandlimit": (["bandlimit", "shaders/circles1.glsl", "--size", "160x160"], 1.5),
    "search": (["search", "shaders/circles1.glsl", "--size", "32"], 1.2),
    "run": (["run", "EXPERIMENT"], 2.5),
    "demo": (["demo", "--shaders", "SHADERS", "--size", "96x96"], 2.0),
}
#: a small experiment: what ``run`` runs, and the tests' runs of circles1
TINY_EXPERIMENT = ("scene:\n  size: 32\nprotocol:\n  spp_truth: 256\nsearch:\n  preset: quick\n"
                   "  kernel: box\n")


def interrupt_arguments(command: str, root, directory) -> list[str]:
    """The arguments of ``INTERRUPTED_COMMANDS[command]``, with an experiment of circles1 and a
    folder of two example shaders written under ``directory`` (``root``: the repository)."""
    import shutil
    from pathlib import Path

    root, directory = Path(root), Path(directory)
    shaders = directory / "shaders"
    shaders.mkdir(exist_ok=True)
    for name in ("pulse", "checker"):
        shutil.copy(root / "shaders" / f"{name}.glsl", shaders)
    experiment = directory / "circles1.yaml"
    experiment.write_text(f"shader: {root}/shaders/circles1.glsl\n{TINY_EXPERIMENT}")
    fill = {"EXPERIMENT": str(experiment), "SHADERS": str(shaders)}
    return [fill.get(a, a) for a in INTERRUPTED_COMMANDS[command][0]]
