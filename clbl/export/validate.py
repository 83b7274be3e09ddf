"""Validation of exported shaders: GLSL and HLSL with glslangValidator (clbl.export.glslang:
Debian's glslang-tools; HLSL through its HLSL front end to SPIR-V, ``-D -V``), WGSL with naga
(clbl.export.webgpu).

Every form is compiled and linked (``-l``: a fragment stage needs ``main``);
forms without a ``main`` of their own (the library, the Shadertoy image shader)
are wrapped in a minimal harness first, as an engine would use them.
"""

from __future__ import annotations

from clbl.export.conventions import file_name, validation_source
from clbl.export.glslang import ExportError, check, compile_hlsl
from clbl.export.webgpu import WebGPUError, validate_wgsl

#: HLSL files and the entry each is checked with: the include through a minimal pixel shader
_HLSL_ENTRY = {"shade_bl.hlsl": None, "shade_bl.ps.hlsl": "clbl_ps"}


def check_hlsl(name: str, text: str) -> None:
    entry = _HLSL_ENTRY.get(name, "clbl_ps")
    if entry is None:
        text += "\nfloat4 clbl_check() : SV_Target { return float4(0.0, 0.0, 0.0, 1.0); }\n"
        entry = "clbl_check"
    compile_hlsl(text, "frag", entry, name)


def check_wgsl(name: str, text: str) -> None:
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
