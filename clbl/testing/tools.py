"""System tools that tests need (glslangValidator, Chromium): ``make test`` installs them
(scripts/system-deps.sh), so a missing one fails the test, on CI and here alike, never skips."""

from __future__ import annotations

import os
import shutil


def require_tool(command: str, package: str, why: str) -> str:
    """The path of ``command``, or a pytest failure naming the package that provides it."""
    path = shutil.which(command)
    if path is None:
        import pytest

        where = "CI" if os.environ.get("CI") == "true" else "this machine"
        pytest.fail(f"{command} is missing on {where}: {why} (sudo apt-get install {package}, "
                    "or make setup)")
    return path
