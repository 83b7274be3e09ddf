"""clbl's Python API: a shader file to a band-limited shader in a notebook or a build script.

    from clbl import api

    shader = api.load("rings.glsl")                  # any convention clbl reads
    bl = api.bandlimit(shader)                       # every candidate, tent, dataflow widths
    found = api.search(shader, preset="quick")       # or let the search choose and fit
    files = api.export(found.bandlimited)            # {file name: text}, every file validated
    api.evaluate(found.bandlimited, size=128).rmse   # against supersampling, on clbl's views

(A module of its own, not the package's top level: ``clbl.bandlimit`` and ``clbl.export`` are
the layers' packages.)

Each function returns an object rather than writing files; the CLI (clbl.cli) and the
experiments (clbl.experiments.run) are built on the same layers, and write what these return.
Errors are those of the layers: :class:`clbl.lang.ShaderError` (with file, line and column) for
a shader, ValueError for an option, :class:`clbl.export.glslang.ExportError` for an export
that fails validation.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from clbl.bandlimit.transform import bandlimit as _transform
from clbl.bandlimit.transform import cell_shader, split_shader
from clbl.bandlimit.widths import DEFAULT_MODEL_CHOICE, DEFAULT_SEARCH, DEFAULT_WIDTHS
from clbl.codegen.opencl import program_source
from clbl.codegen.pretty import pretty
from clbl.experiments.results import METRICS_FILE
from clbl.experiments.results import load_result as _load_result
from clbl.export.forms import EXPORT_TARGETS, export_all
from clbl.export.validate import check_all
from clbl.ga.presets import preset as _preset
from clbl.ga.search import SearchResult, run_search
from clbl.ir import nodes as N
from clbl.lang.conventions import SourceOptions
from clbl.library.spec import DEFAULT_KERNEL
from clbl.protocol import Evaluation, Protocol
from clbl.protocol import evaluate as _evaluate
from clbl.render import ShaderProgram
from clbl.scene import View, view_set
from clbl.shader import Shader
from clbl.shader import load as _load

__all__ = ["BandLimited", "Searched", "load", "bandlimit", "search", "export", "render",
           "evaluate", "load_result", "DEFAULT_KERNEL", "EXPORT_TARGETS"]


@dataclass(frozen=True)
class BandLimited:
    """A band-limited shader: ``root`` is its IR (it reads ``sigma``, the footprint), made from
    ``shader`` (as loaded) under the pixel filter ``kernel``."""

    shader: Shader
    root: N.Expr
    kernel: str
    replaced: tuple[int, ...] = ()
    description: str = ""  # how it was made, in words (the exports' header)
    notes: tuple[str, ...] = ()  # what a user should know about it (an old result's format)

    def glsl(self, name: str = "shade_bl") -> str:
        """Readable GLSL-subset text of the band-limited function (what ``clbl bandlimit``
        writes as bandlimited.glsl)."""
        return pretty(self.root, name=name, header=self.description)

    def opencl(self) -> str:
        """The whole OpenCL C program clbl renders it with."""
        return program_source(self.root)


@dataclass(frozen=True)
class Searched:
    """What :func:`search` found: ``result`` (the genome, fitted widths, the final
    evaluations on the training and held-out views, the log) and the shader it makes."""

    result: SearchResult
    bandlimited: BandLimited


def _shader(shader: Shader | str | Path, options: SourceOptions | None = None) -> Shader:
    return shader if isinstance(shader, Shader) else load(shader, options)


def load(path: str | Path, options: SourceOptions | None = None) -> Shader:
    """Read, preprocess, parse and check a shader file in any convention clbl reads
    (Shadertoy, The Book of Shaders, three.js, Godot, a plain function; docs/conventions.md).
    ``options`` names an entry, a convention, defines, uniform values..."""
    return _load(path, options)


def bandlimit(shader: Shader | str | Path, replace: str | Iterable[int] = "all",
              kernel: str = DEFAULT_KERNEL, widths: str = DEFAULT_WIDTHS,
              samples: int | dict[int, int] | None = None, cells: bool = False,
              split: int | None = None) -> BandLimited:
    """The shader with candidate nodes replaced by their band-limited forms (``replace``:
    "all", "none" or site ids, as ``clbl check`` lists them), the replaced nodes' widths from
    the model ``widths``; ``samples`` gives them the local sampling rule at k points instead;
    ``cells``: the whole shader by the cell rule; ``split``: the result at that many points of
    the footprint, each band-limited under the rest of it (docs/method.md §4)."""
    s = _shader(shader)
    if cells:
        bl = cell_shader(s.root, kernel)
        how = "the cell rule"
    else:
        bl = _transform(s.root, replace if isinstance(replace, str) else list(replace),
                        kernel, widths, samples)
        how = (f"widths={widths} replaced={list(bl.replaced)}"
               + (f" samples={samples}" if samples else ""))
    root = bl.root
    if split is not None:
        root = split_shader(root, split, kernel).root
        how += f" split={split}"
    return BandLimited(s, root, kernel, bl.replaced,
                       f"{s.checked.filename} band-limited by clbl: kernel={kernel} {how}")


def search(shader: Shader | str | Path, preset: str = "quick", seed: int = 0,
           kernel: str = DEFAULT_KERNEL, widths: Sequence[str] = DEFAULT_SEARCH,
           size: int = 256, protocol: Protocol = Protocol(),
           show_progress: bool = False, width_choice: str = DEFAULT_MODEL_CHOICE) -> Searched:
    """Search which nodes to band-limit and fit their widths against a supersampled reference,
    then evaluate the result on clbl's training and held-out views at ``size``² (``preset``:
    the budget, "quick" or "paper"; ``width_choice``: "node" or "shader", how the models of
    several ``widths`` are chosen; docs/method.md §5)."""
    s = _shader(shader)
    result = run_search(s, _preset(preset), seed=seed, kernel=kernel, protocol=protocol,
                        size=size, widths=tuple(widths), show_progress=show_progress,
                        width_choice=width_choice)
    if result.final_root is None:
        raise RuntimeError("the search was interrupted before it evaluated any shader")
    fade = f", fade scale {result.fade_scale:g}" if result.fade_scale not in (None, 1.0) else ""
    how = (f"the search's fallback ({result.fallback_rule or 'local'}, "
           f"{result.local_samples} points{fade})" if result.fallback_rule or result.local_samples
           else f"searched nodes {result.chosen}")
    root = result.final_root
    assert isinstance(root, N.Expr)
    return Searched(result, BandLimited(s, root, kernel, tuple(result.chosen),
                                        f"{s.checked.filename} band-limited by clbl: "
                                        f"kernel={kernel} {how}"))


def load_result(directory: str | Path) -> BandLimited:
    """The band-limited shader of a result folder that ``clbl search``, ``run``, ``sweep``
    or ``bandlimit`` wrote, checked against what it records."""
    directory = Path(directory)
    loaded = _load_result(directory)  # (it has checked the kernel metrics.json names)
    kernel = json.loads((directory / METRICS_FILE).read_text())["kernel"]
    return BandLimited(loaded.shader, loaded.root, kernel,
                       description=f"{loaded.shader.checked.filename}: band-limited by clbl",
                       notes=tuple(loaded.notes))


def export(bl: BandLimited, targets: Iterable[str] = EXPORT_TARGETS,
           validate: bool = True) -> dict[str, str]:
    """The band-limited shader as files for engines, {file name: text}: in the convention its
    source came in, and GLSL, HLSL and WGSL functions with an entry computing the footprint from
    screen derivatives (docs/architecture.md); each validated (glslangValidator, naga) unless
    ``validate`` is false."""
    files = export_all(bl.root, bl.description, tuple(targets), bl.shader.source)
    if validate:
        check_all(files, bl.shader.source)
    return files


def render(shader: Shader | str | Path, views: str | Sequence[View] = "paper", size: int = 256,
           protocol: Protocol = Protocol()) -> Evaluation:
    """The shader itself at 1 and n samples against the ground truth on a view set at
    ``size``² (or on ``views`` as given): images, errors, FLIP, times (docs/evaluation.md)."""
    return _evaluate(_shader(shader), _views(views, size), protocol)


def evaluate(bl: BandLimited, views: str | Sequence[View] = "paper", size: int = 256,
             protocol: Protocol = Protocol()) -> Evaluation:
    """The band-limited shader beside what :func:`render` gives (errors, FLIP, times:
    docs/evaluation.md)."""
    return _evaluate(bl.shader, _views(views, size), protocol,
                     variants={"bl": ShaderProgram(bl.root)})


def _views(views: str | Sequence[View], size: int) -> list[View]:
    return list(view_set(views, size, size)) if isinstance(views, str) else list(views)
