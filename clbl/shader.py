"""A loaded shader: read in its convention (clbl.lang.conventions), preprocessed, parsed,
type-checked, its uniforms bound, elaborated, canonicalized and with its piecewise
subprograms recognized, ready for any pass.

source file → preprocessor → AST (+ the convention's declarations and entry wrapper) →
checked AST (+ uniform values) → IR.
"""

from __future__ import annotations

import warnings

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping

from clbl.bandlimit.cells import recognize_cells
from clbl.bandlimit.recognize import recognize
from clbl.bandlimit.screen import (SUPERSAMPLED_STEP, has_screen_derivatives,
                                   resolve_screen_derivatives)
from clbl.bandlimit.transform import candidates
from clbl.ir import nodes as N
from clbl.ir.canonical import canonicalize
from clbl.ir.elaborate import Elaborator, constant_value, elaborate
from clbl.ir.make import make_swizzle
from clbl.lang import ast
from clbl.lang.conventions import (WRAPPER, Choice, SourceOptions, UniformValue, choose,
                                   uniform_values, unset_warning, wrapper_source)
from clbl.lang.parser import parse, parse_preprocessed
from clbl.lang.typecheck import CheckedShader, Site, check
from clbl.source import PreprocessOptions, Preprocessed, SourceFile, Version, preprocess
from clbl.source.errors import ShaderError
from clbl.source.files import from_text, on_deep_stack, read_source

__all__ = ["Shader", "SourceOptions", "from_source", "load"]


@dataclass(frozen=True)
class Source:
    """What the author wrote and how clbl read it: the export writes the band-limited shader
    back in the same convention from this."""

    choice: Choice
    program: ast.Program  # the author's items only
    preprocessed: Preprocessed
    uniforms: Mapping[str, UniformValue] = field(default_factory=dict)
    options: SourceOptions = SourceOptions()
    alpha: float | None = 1.0  # a vec4 colour's alpha where it is a constant, else None

    @property
    def convention(self) -> str:
        return self.choice.convention.name

    @property
    def version(self) -> Version:
        return self.preprocessed.version


@dataclass(frozen=True)
class Shader:
    name: str
    checked: CheckedShader
    root: N.Expr
    sites: dict[int, Site] = field(default_factory=dict)  # source sites and piecewise ones
    source: Source | None = None
    hand_antialiased: bool = False  # reads dFdx, dFdy or fwidth (see hand_removed, HAND_NOTE)

    @property
    def candidates(self) -> list[Site]:
        """Band-limiting candidates that reach the output, in id order."""
        return [self.sites[i] for i in candidates(self.root)]

    @property
    def channels(self) -> int:
        return 1 if self.checked.output == "float" else 3

    def hand_removed(self) -> "Shader":
        """The shader with its hand antialiasing taken out, as 16× supersampling takes it:
        every dFdx, dFdy and fwidth over a 4×4 grid's subpixel, a quarter of the pixel's (an
        edge's smoothstep nearly the step it smooths, a line of one pixel a quarter wide),
        which clbl band-limits and the ground truth supersamples in its place."""
        root, sites, alpha, _ = prepare(self.checked, hand=False)
        source = None if self.source is None else replace(self.source, alpha=alpha)
        return Shader(self.name, self.checked, root, sites, source)


#: what the CLI says of a shader that antialiases by hand (Shader.hand_antialiased)
HAND_NOTE = ("the shader antialiases by hand (dFdx, dFdy or fwidth): clbl band-limits, and the "
             "ground truth supersamples, the shader as 16x supersampling draws it (its "
             "derivatives over a quarter pixel); 'hand' is the shader as written at 1 spp")


def colour(checked: CheckedShader, root: N.Expr) -> tuple[N.Expr, float | None]:
    """The shader's channels (the RGB of a vec4 colour) and a vec4's alpha where constant."""
    if checked.output != "vec4":
        return root, 1.0
    alpha = constant_value(make_swizzle(root, (3,)))
    return make_swizzle(root, (0, 1, 2)), None if alpha is None else float(alpha[0])


def prepare(checked: CheckedShader, hand: bool = True
            ) -> tuple[N.Expr, dict[int, Site], float | None, bool]:
    """The IR every pass starts from, every candidate site (source sites, then the
    recognized subprograms, each shown at the first source site it covers), the alpha, and
    whether the shader antialiases by hand (reads dFdx, dFdy or fwidth).  ``hand``: those
    over the pixel (the shader's own antialiasing), else over a 4×4 supersampling grid's."""
    root, alpha = colour(checked, elaborate(checked))
    derivatives = has_screen_derivatives(root)
    root = resolve_screen_derivatives(root, 1.0 if hand else SUPERSAMPLED_STEP)
    root, covered = recognize(canonicalize(root), first_site=len(checked.sites))
    sites = dict(checked.sites)
    for site, inside in covered.items():
        first = checked.sites[inside[0]]
        sites[site] = replace(first, id=site, builtin="piecewise", covers=inside)
    root, cells = recognize_cells(root, first_site=len(sites))
    for site, (inside, span, kind) in cells.items():
        shown = sites[inside[0]].span if inside else span or checked.entry.span
        sites[site] = Site(site, kind, shown, inside)
    return root, sites, alpha, derivatives


def read(file: SourceFile, options: SourceOptions = SourceOptions(),
         path: str | Path | None = None) -> tuple[CheckedShader, Source]:
    """Preprocess, parse, choose the convention, check and bind ``file``."""
    pp = PreprocessOptions(dict(options.defines), tuple(options.include_dirs), lenient=True)
    pre = preprocess(file, pp, path)
    program = parse_preprocessed(pre)
    choice = choose(program, options.convention, options.entry, options.output)
    conv = choice.convention
    # the convention decides the version (GL_ES, __VERSION__) of a source without #version
    pp = replace(pp, lenient=False, version=conv.version, predefined=dict(conv.predefined))
    first, pre = pre, preprocess(file, pp, path)
    if not pre.same_output(first):  # (most sources read no macro the convention predefines)
        program = parse_preprocessed(pre)
    choice = choose(program, conv.name, choice.author_entry, options.output)
    text = wrapper_source(choice, program, options)
    provided = parse(text, f"<{conv.name}>").items if text else ()
    merged = program.replace(items=tuple(provided) + program.items)
    checked = check(merged, WRAPPER if text else choice.author_entry,
                    frozenset(map(id, provided)))
    elaborator = Elaborator(checked)
    initial: dict[str, tuple | None] = {}  # (None: an initializer that is not a constant)
    for g in checked.uniforms:
        if g.init is not None:
            initial[g.name] = constant_value(elaborator.expr(g.init, [elaborator.globals]))
    values = uniform_values(choice, checked.uniforms, options, initial,
                            used=ast.referenced(merged))
    bindings = {v.name: ("input", v.input) if v.value is None else ("value", v.value)
                for v in values.values()}
    unset = tuple(unset_warning(g) for g in _unset(checked, values))
    checked = replace(checked, bindings=bindings, warnings=checked.warnings + unset)
    return checked, Source(choice, program, pre, values, options)


def _unset(checked: CheckedShader, values: Mapping[str, UniformValue]) -> list:
    """The declarations of the uniforms that read GL's 0 because nothing sets them."""
    return [g for g in checked.uniforms if g.name in values and values[g.name].source == "unset"]


def _shader(name: str, checked: CheckedShader, source: Source) -> Shader:
    """The recursive passes run on a deep stack of their own (the same depth from every
    caller: clbl.source.files); the warnings are the caller's, located at its call."""
    root, sites, alpha, hand = on_deep_stack(prepare, checked)
    _check_unset(checked, source, root)
    for warning in checked.warnings:  # (the CLI shows them located: clbl.cli._guard)
        warnings.warn(warning, stacklevel=3)
    return Shader(name, checked, root, sites, replace(source, alpha=alpha), hand)


#: the points over a canvas (its span of texture units in each axis) where _check_unset looks
#: for a pattern: a grid a little off the canvas's own, so that no point sits on a cell's edge
PROBES = 24


def _check_unset(checked: CheckedShader, source: Source, root: N.Expr) -> None:
    """A shader that draws one value everywhere with its unset uniforms at GL's 0 (a colour
    uniform times the pattern: black) has nothing to band-limit: an error at the first of
    them, naming them all, rather than a black result."""
    import numpy as np

    from clbl.ir.evaluate import evaluate_ir
    from clbl.ir.mapper import input_names
    from clbl.scene.inputs import DEFAULT_TIME

    unset = _unset(checked, source.uniforms)
    if not unset:
        return
    grid = (np.arange(PROBES, dtype=np.float32) + 0.37) / PROBES * np.float32(source.options.span)
    s, t = (a.ravel() for a in np.meshgrid(grid, grid))
    n = s.size
    along = {"uv": np.stack([s, t], -1), "position": np.stack([s, np.zeros(n), t], -1),
             "normal": np.tile([0.0, 1.0, 0.0], (n, 1)), "light_dir": np.tile(
                 [0.48, 0.8, 0.36], (n, 1)), "view_dir": np.tile([0.0, 0.6, 0.8], (n, 1)),
             "time": np.full(n, DEFAULT_TIME), "sigma": np.full((n, 2), 1e-3),
             "sigma_st": np.zeros(n)}
    inputs = {name: np.asarray(along[name], np.float32) for name in input_names(root)}
    if not inputs:
        return  # (no per-pixel input at all: the author's own constant)
    values = np.asarray(evaluate_ir(root, inputs), np.float64).reshape(n, -1)
    values = values[np.isfinite(values).all(axis=1)]
    if len(values) and np.ptp(values, axis=0).max() == 0.0:
        names = ", ".join(repr(g.name) for g in unset)
        first = unset[0]
        raise ShaderError(
            f"with {names} at 0, as GL leaves a uniform the application never sets, the shader "
            "draws one colour everywhere: nothing to band-limit. Give "
            f"{'it a value' if len(unset) == 1 else 'them values'} in the source ('uniform {first.ty} "
            f"{first.name} = ...;'), with --uniform {first.name}=VALUE, or in the YAML's "
            "source.uniforms", first.span)


def from_source(text: str, filename: str = "<string>",
                options: SourceOptions | str | None = None) -> Shader:
    """A shader from source text (``options`` as a string: the entry, for short)."""
    options = _options(options)
    checked, source = on_deep_stack(read, from_text(text, filename), options)
    return _shader(Path(filename).stem, checked, source)


def load(path: str | Path, options: SourceOptions | str | None = None) -> Shader:
    """Load a shader file; raises :class:`clbl.lang.ShaderError` on any problem in it."""
    options = _options(options)
    checked, source = on_deep_stack(read, read_source(path), options, path)
    return _shader(Path(path).stem, checked, source)


def _options(options: SourceOptions | str | None) -> SourceOptions:
    if options is None:
        return SourceOptions()
    if isinstance(options, str):
        return SourceOptions(entry=options)
    return options
