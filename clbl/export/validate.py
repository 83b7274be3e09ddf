"""Validation of exported shaders: GLSL and HLSL with glslangValidator (Debian's glslang-tools;
HLSL through its HLSL front end to SPIR-V, ``-D -V``), WGSL with naga (clbl.export.webgpu).

Every form is compiled and linked (``-l``: a fragment stage needs ``main``);
forms without a ``main`` of their own (the library, the Shadertoy image shader)
are wrapped in a minimal harness first, as an engine would use them.
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

from clbl.export.conventions import file_name, validation_source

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


#: HLSL files and the entry each is checked with: the include through a minimal pixel shader
_HLSL_ENTRY = {"shade_bl.hlsl": None, "shade_bl.ps.hlsl": "clbl_ps"}


def check_hlsl(name: str, text: str) -> None:
    entry = _HLSL_ENTRY.get(name, "clbl_ps")
    if entry is None:
        text += "\nfloat4 clbl_check() : SV_Target { return float4(0.0, 0.0, 0.0, 1.0); }\n"
        entry = "clbl_check"
    compile_hlsl(text, "frag", entry, name)


def check_wgsl(name: str, text: str) -> None:
    from clbl.export.webgpu import WebGPUError, validate_wgsl

    try:
        validate_wgsl(text, name)
    except WebGPUError as exc:
        raise ExportError(f"{name} failed validation:\n{exc}") from None


def check_all(files: dict[str, str], source=None) -> list[str]:
    """Validate every export form: GLSL with glslangValidator (non-standalone ones as 330 core
    and 300 es; the form of ``source``'s convention as its environment compiles it), HLSL with
    its HLSL front end to SPIR-V, WGSL with naga (wgpu)."""
    checked = []
    own = file_name(source) if source is not None else None
    for name, text in files.items():
        if name == own:
            whole = validation_source(name, text, source)
            check(name, whole)
            checked.append(f"{name} ({source.convention}, as {whole.splitlines()[0][9:]})")
            continue
        if name.endswith(".hlsl"):
            check_hlsl(name, text)
            checked.append(f"{name} (HLSL -> SPIR-V)")
            continue
        if name.endswith(".wgsl"):
            check_wgsl(name, text)
            checked.append(f"{name} (WGSL, naga)")
            continue
        versions = [None] if text.startswith("#version") else ["330 core", "300 es"]
        for version in versions:
            check(name, text, version)
            checked.append(f"{name} ({version or text.splitlines()[0][9:]})")
    return checked
