"""A loaded shader: parsed, type-checked, elaborated, canonicalized and with its piecewise
subprograms recognized, ready for any pass."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from clbl.bandlimit.recognize import recognize
from clbl.bandlimit.transform import candidates
from clbl.ir import nodes as N
from clbl.ir.canonical import canonicalize
from clbl.ir.elaborate import elaborate
from clbl.lang.parser import parse, parse_file
from clbl.lang.typecheck import CheckedShader, Site, check


@dataclass(frozen=True)
class Shader:
    name: str
    checked: CheckedShader
    root: N.Expr
    sites: dict[int, Site] = field(default_factory=dict)  # source sites and piecewise ones

    @property
    def candidates(self) -> list[Site]:
        """Band-limiting candidates that reach the output, in id order."""
        return [self.sites[i] for i in candidates(self.root)]

    @property
    def channels(self) -> int:
        return 3 if self.checked.output == "vec3" else 1


def prepare(checked: CheckedShader) -> tuple[N.Expr, dict[int, Site]]:
    """The IR every pass starts from, and every candidate site (source sites, then the
    recognized subprograms, each shown at the first source site it covers)."""
    root, covered = recognize(canonicalize(elaborate(checked)), first_site=len(checked.sites))
    sites = dict(checked.sites)
    for site, inside in covered.items():
        first = checked.sites[inside[0]]
        sites[site] = replace(first, id=site, builtin="piecewise", covers=inside)
    return root, sites


def _shader(name: str, checked: CheckedShader) -> Shader:
    root, sites = prepare(checked)
    return Shader(name, checked, root, sites)


def from_source(source: str, filename: str = "<string>", entry: str = "shade") -> Shader:
    return _shader(Path(filename).stem, check(parse(source, filename), entry))


def load(path: str | Path, entry: str = "shade") -> Shader:
    """Load a shader file; raises :class:`clbl.lang.ShaderError` on any problem in it."""
    return _shader(Path(path).stem, check(parse_file(path), entry))
