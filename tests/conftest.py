"""Guards for the whole suite."""

from __future__ import annotations

import signal

import pytest


@pytest.fixture(autouse=True)
def _sigint_left_as_found():
    """A test must not leave Ctrl-C ignored: the clbl processes later tests start inherit an
    ignored SIGINT, and the Ctrl-C tests (tests/test_hardening_runs.py, tests/test_sweep.py)
    then fail far from the cause.  The test that leaves it so fails here, and the handler is
    put back for the rest of the worker's tests."""
    before = signal.getsignal(signal.SIGINT)
    yield
    after = signal.getsignal(signal.SIGINT)
    if after is not before:
        signal.signal(signal.SIGINT, before)
        pytest.fail(f"the test left SIGINT's handler changed ({before!r} -> {after!r})")


#: the files whose tests take longest on 2 cores (``pytest --durations=0``, summed per file),
#: longest first: ``make test`` hands each file to one worker in collection order
#: (``--dist loadfile --no-loadscope-reorder``), and these are collected first, so that the
#: file a worker ends the run with is a short one.  xdist's own order (most tests first) left
#: the metamorphic searches (335 s, 24 tests) to start late and run alone at the end.  A file
#: missing here only runs in its place; the order changes no result.
LONGEST_FIRST = ("test_metamorphic_search.py", "test_faithful.py", "test_hardening_runs.py",
                 "test_errors.py", "test_metamorphic.py", "test_fuzz.py", "test_conventions.py",
                 "test_export.py", "test_language.py", "test_builtins.py", "test_viewer.py",
                 "test_bandlimit.py", "test_codegen.py", "test_honesty.py")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # (stable: a file's order)
