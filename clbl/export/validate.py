"""Validation of exported GLSL with glslangValidator (Debian's glslang-tools).

Every form is compiled and linked (``-l``: a fragment stage needs ``main``);
forms without a ``main`` of their own (the library, the Shadertoy image shader)
are wrapped in a minimal harness first, as an engine would use them.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

TOOL = "glslangValidator"


class ExportError(RuntimeError):
    """Exported GLSL failed validation (the message shows the validator's errors)."""


def validator() -> str:
    path = shutil.which(TOOL)
    if path is None:
        raise ExportError(f"{TOOL} not found; install it with: apt-get install glslang-tools")
    return path


def _wrap(name: str, text: str, version: str) -> str:
    head = f"#version {version}\n" + ("precision highp float;\nprecision highp int;\n"
                                      if version.endswith("es") else "")
    if name == "shadertoy.glsl":
        return (head + "uniform vec3 iResolution;\nuniform float iTime;\nout vec4 clbl_out;\n"
                + text + "\nvoid main() { mainImage(clbl_out, gl_FragCoord.xy); }\n")
    return head + "out vec4 clbl_out;\n" + text + "\nvoid main() { clbl_out = vec4(0.0); }\n"


def check(name: str, text: str, version: str | None = None) -> None:
    """Raise :class:`ExportError` unless ``text`` compiles and links as a fragment shader."""
    source = text if text.startswith("#version") else _wrap(name, text, version or "330 core")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "shader.frag"
        path.write_text(source)
        proc = subprocess.run([validator(), "-l", str(path)], capture_output=True, text=True)
    if proc.returncode != 0:
        errors = "\n".join(l for l in proc.stdout.splitlines() if "ERROR" in l) or proc.stdout
        raise ExportError(f"{name} ({version or source.splitlines()[0]}) failed validation:\n"
                          f"{errors.strip()}")


def check_all(files: dict[str, str]) -> list[str]:
    """Validate every export form (non-standalone ones as 330 core and 300 es)."""
    checked = []
    for name, text in files.items():
        versions = [None] if text.startswith("#version") else ["330 core", "300 es"]
        for version in versions:
            check(name, text, version)
            checked.append(f"{name} ({version or text.splitlines()[0][9:]})")
    return checked
