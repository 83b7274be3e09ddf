"""The code passes its linters, with the settings in pyproject.toml, so that `make test` fails
on them as on a test: ruff (pyflakes' checks: unused and undefined names, imports that shadow,
f-strings without fields...) and mypy (types, on the modules not on pyproject's list of those
not yet clean; that list only shrinks)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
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


def test_the_modules_mypy_skips_are_exactly_those_not_yet_clean(tmp_path):
    """pyproject's list of modules whose errors mypy ignores holds no module that has become
    clean (take it off the list) and every one that is not."""
    settings = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]
    skipped = {m for o in settings.get("overrides", []) if o.get("ignore_errors")
               for m in o["module"]}
    config = tmp_path / "mypy.ini"
    lines = ["[mypy]"] + [f"{k} = {v}" for k, v in settings.items()
                          if k not in ("overrides", "files")]
    config.write_text("\n".join(lines) + "\n")
    done = _mypy("--config-file", str(config), "--cache-dir", str(tmp_path / "cache"), "clbl")
    failing = {re.sub(r"\.py$", "", m.group(1)).replace("/", ".")
               for m in re.finditer(r"^(clbl/[\w/]+\.py):\d+: error:", done.stdout, re.M)}
    assert done.returncode in (0, 1), done.stdout + done.stderr
    assert sorted(skipped - failing) == [], "clean now: take these off pyproject's list"
    assert sorted(failing - skipped) == [], done.stdout
