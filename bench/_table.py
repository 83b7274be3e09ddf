"""What every bench script shares: the plain-text table it prints (first column left-aligned,
the rest right), the JSON record it writes, and the shaders it is given (the suite by name,
other files with their corpus options)."""

from __future__ import annotations

import json
import sys
from pathlib import Path


def table(headers: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(headers)]
    line = lambda cells: "  ".join(c.rjust(w) if i else c.ljust(w)  # noqa: E731
                                   for i, (c, w) in enumerate(zip(cells, widths)))
    return "\n".join([line(headers), line(["-" * w for w in widths])] + [line(r) for r in rows])


def write_json(path: str | Path, record: dict) -> Path:
    """Write ``record`` to ``path`` as indented JSON (its folder made first) and say so on
    stderr, which leaves stdout to the tables."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {path}", file=sys.stderr)
    return path


ROOT = Path(__file__).resolve().parents[1]


def replace_all_parser(doc: str, shaders: str, name: str):
    """The arguments of a bench that band-limits shaders replace-all and evaluates them:
    ``--shaders`` (suite shaders by name, default ``shaders``), ``--files`` (other shader
    files), ``--widths``, ``--kernel``, ``--size`` and ``--json`` (out/bench/NAME.json)."""
    import argparse

    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--shaders", default=shaders, help="suite shaders by name")
    parser.add_argument("--files", default="", help="other shader files (corpus options read)")
    parser.add_argument("--widths", default="gradient")
    parser.add_argument("--kernel", default="tent")
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--json", type=Path, default=ROOT / "out" / "bench" / f"{name}.json")
    return parser


def add_lane_arguments(parser, lanes: str) -> None:
    """``--lanes`` (lane counts to sweep, default ``lanes``) and ``--rounds`` (interleaved
    timing rounds, the fastest kept): the arguments of the benches that time lane widths."""
    from clbl.codegen.opencl import LANE_CHOICES

    parser.add_argument("--lanes", default=lanes,
                        help=f"comma-separated lane counts to sweep (of {LANE_CHOICES})")
    parser.add_argument("--rounds", type=int, default=3,
                        help="interleaved timing rounds; the fastest is kept")


def lane_counts(parser, args) -> list[int]:
    """``--lanes`` parsed, the default lane count always among them (the comparisons' base)."""
    from clbl.codegen.opencl import DEFAULT_LANES, LANE_CHOICES

    counts = sorted({int(x) for x in args.lanes.split(",")} | {DEFAULT_LANES})
    if any(n not in LANE_CHOICES for n in counts):
        parser.error(f"--lanes must be among {LANE_CHOICES}")
    return counts


def shader_paths(args) -> list[Path]:
    return ([ROOT / "shaders" / f"{n}.glsl" for n in args.shaders.split(",") if n]
            + [Path(f) for f in args.files.split(",") if f])


def load_shader(path: Path):
    """The shader at ``path``; a file of the convention corpus with its ``// clbl:`` options
    (tests/test_conventions.py reads them, on the default canvas)."""
    from clbl.scene.inputs import DEFAULT_CANVAS
    from clbl.shader import load

    if "conventions" not in path.parts:
        return load(path)
    if str(ROOT / "tests") not in sys.path:
        sys.path.insert(0, str(ROOT / "tests"))
    from test_conventions import options

    return load(path, options(path, DEFAULT_CANVAS))
