"""A loaded shader: parsed, type-checked and elaborated, ready for any pass."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from clbl.ir import nodes as N
from clbl.ir.elaborate import candidate_sites, elaborate
from clbl.lang.parser import parse, parse_file
from clbl.lang.typecheck import CheckedShader, Site, check


@dataclass(frozen=True)
class Shader:
    name: str
    checked: CheckedShader
    root: N.Expr

    @property
    def candidates(self) -> list[Site]:
        """Band-limiting candidates that reach the output, in source order."""
        live = candidate_sites(self.root)
        return [s for s in self.checked.sites.values() if s.id in live]

    @property
    def channels(self) -> int:
        return 3 if self.checked.output == "vec3" else 1


def from_source(source: str, filename: str = "<string>", entry: str = "shade") -> Shader:
    checked = check(parse(source, filename), entry)
    return Shader(Path(filename).stem, checked, elaborate(checked))


def load(path: str | Path, entry: str = "shade") -> Shader:
    """Load a shader file; raises :class:`clbl.lang.ShaderError` on any problem in it."""
    checked = check(parse_file(path), entry)
    return Shader(Path(path).stem, checked, elaborate(checked))
