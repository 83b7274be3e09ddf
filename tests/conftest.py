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
