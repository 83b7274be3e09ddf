"""glslangValidator, the reference compiler clbl checks its GLSL and HLSL with (Debian's
glslang-tools): a GLSL fragment shader compiled and linked, HLSL compiled to SPIR-V through its
HLSL front end (``-D -V``).  Each run is bounded in time, and a crash or hang of the tool is an
:class:`ExportError` that says so.  clbl.export.validate checks every exported form with it;
clbl.export.webgpu runs the SPIR-V it compiles."""

from __future__ import annotations

import shutil
import signal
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


VALIDATOR_TIMEOUT_S = 120  # a validation of clbl's largest exports takes a few seconds


def _validate(args: list[str], what: str) -> subprocess.CompletedProcess:
    """glslangValidator on ``args``, bounded in time; a crash (a signal, as SIGFPE on a
    constant INT_MIN / -1 in its HLSL front end) or a hang is an ExportError that says so."""
    try:
        proc = subprocess.run([validator(), *args], capture_output=True, text=True,
                              timeout=VALIDATOR_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise ExportError(f"{what}: glslangValidator did not finish in {VALIDATOR_TIMEOUT_S} s"
                          ) from None
    if proc.returncode < 0:
        try:
            name = signal.Signals(-proc.returncode).name
        except ValueError:
            name = f"signal {-proc.returncode}"
        raise ExportError(f"{what}: glslangValidator crashed ({name}) validating it; its "
                          f"output: {(proc.stdout + proc.stderr).strip() or '(none)'}")
    return proc


def check(name: str, text: str, version: str | None = None) -> None:
    """Raise :class:`ExportError` unless ``text`` compiles and links as a fragment shader."""
    source = text if text.startswith("#version") else _wrap(name, text, version or "330 core")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "shader.frag"
        path.write_text(source)
        proc = _validate(["-l", str(path)], f"{name} ({version or source.splitlines()[0]})")
    if proc.returncode != 0:
        errors = "\n".join(l for l in proc.stdout.splitlines() if "ERROR" in l) or proc.stdout
        raise ExportError(f"{name} ({version or source.splitlines()[0]}) failed validation:\n"
                          f"{errors.strip()}")


def compile_hlsl(text: str, stage: str, entry: str, name: str = "shader.hlsl") -> bytes:
    """SPIR-V of HLSL ``text`` by glslangValidator's HLSL front end (``-D -V``), stage ``frag``
    or ``comp``; :class:`ExportError` with the compiler's errors otherwise."""
    with tempfile.TemporaryDirectory() as tmp:
        src, spv = Path(tmp) / name, Path(tmp) / "out.spv"
        src.write_text(text)
        proc = _validate(["-D", "-V", "-S", stage, "-e", entry, "-o", str(spv), str(src)],
                         f"{name} ({stage} entry {entry})")
        if proc.returncode != 0:
            errors = "\n".join(l for l in proc.stdout.splitlines() if "ERROR" in l) or proc.stdout
            raise ExportError(f"{name} ({stage} entry {entry}) failed validation:\n{errors.strip()}")
        return spv.read_bytes()
