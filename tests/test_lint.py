"""The code passes pyflakes' checks (ruff's F rules: unused and undefined names, imports
that shadow, f-strings without fields...), so `make test` fails on them as on a test."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_finds_nothing():
    ruff = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    if not Path(ruff).exists():
        pytest.fail("ruff is not installed: make test installs it (setup.cfg's test extra)")
    done = subprocess.run([ruff, "check", "--select", "F", "--output-format", "concise",
                           "clbl", "tests", "bench"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
