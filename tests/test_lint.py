"""The code passes its linters, with the settings in pyproject.toml, so that `make test` fails
on them as on a test: ruff (pyflakes' checks: unused and undefined names, imports that shadow,
f-strings without fields...) and mypy (types, over the whole package, no module excepted)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tool(name: str) -> str:
    path = shutil.which(name) or str(Path(sys.executable).with_name(name))
    if not Path(path).exists():
        pytest.fail(f"{name} is not installed: make test installs it (setup.cfg's test extra)")
    return path


def _mypy(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([_tool("mypy"), "--no-color-output", *args], cwd=ROOT,
                          capture_output=True, text=True)


def test_ruff_finds_nothing():
    done = subprocess.run([_tool("ruff"), "check", "--output-format", "concise",
                           "clbl", "tests", "bench"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_mypy_finds_nothing():
    done = _mypy()
    assert done.returncode == 0, done.stdout + done.stderr
