"""The ``clbl`` command line: commands only parse options, build settings and
call the library.  Shader errors print their located message, never a traceback."""

from __future__ import annotations

import contextlib
import functools
import math
import os
import re
import sys
import time
import warnings
from pathlib import Path
from typing import Any, cast

import click

from clbl.bandlimit.primitives import DEFAULT_KERNEL, KERNELS
from clbl.bandlimit.widths import CHOICES as WIDTH_CHOICES
from clbl.bandlimit.local import SAMPLE_COUNTS
from clbl.bandlimit.transform import describe_fallback
from clbl.bandlimit.widths import (DEFAULT_MODEL_CHOICE, DEFAULT_SEARCH, DEFAULT_WIDTHS,
                                   MODEL_CHOICES, Width)
from clbl.bandlimit.widths import SEARCHABLE as SEARCH_WIDTHS
from clbl.export.forms import EXPORT_TARGETS
from clbl.ga.presets import PRESETS
from clbl.scene.sampling import BASELINES
from clbl.scene import FOOTPRINT_CONVENTIONS, GEOMETRIES
from clbl.lang.conventions import CONVENTIONS, MAX_CANVAS
from clbl.limits import (MAX_SIGMA_PX, MAX_SPP_BASELINE, MAX_SPP_TRUTH, MAX_WORKERS,
                         MIN_SIGMA_PX, MIN_SPP_TRUTH)
from clbl.library.spec import Filter
from clbl.scene.inputs import DEFAULT_CANVAS, DEFAULT_CANVAS_SPAN, DEFAULT_TIME
from clbl.source.errors import ShaderError, ShaderWarning

EXIT_SHADER, EXIT_DEVICE, EXIT_BUILD, EXIT_CONFIG, EXIT_OUTPUT = 2, 3, 4, 5, 6
EXIT_INTERNAL = 70  # (sysexits' EX_SOFTWARE) a bug in clbl: _internal_error
DEMO_KERNEL, DEMO_WIDTHS = DEFAULT_KERNEL.value, DEFAULT_WIDTHS.value  # accurate, ~12x cheaper than 16 spp
KERNEL_CHOICES = [*KERNELS, "gaussian"]  # "gaussian" is read as "gauss"
WIDTH_NAMES = [w.value for w in WIDTH_CHOICES]
TARGET_NAMES = [t.value for t in EXPORT_TARGETS]


def _kernel(ctx, param, value: str) -> Filter:
    """The pixel filter an option names ("gaussian" too), parsed once here."""
    return Filter.parse("gauss" if value == "gaussian" else value)


def _guard(fn):
    """Turn expected failures into a message and an exit code."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from clbl.device import DeviceError
        from clbl.interrupt import checkpoint
        from clbl.io import ImageError
        from clbl.protocol import ProtocolError
        from clbl.io.outdir import record_outputs
        from clbl.render import DeviceMemoryError, KernelBuildError

        started = time.time()
        warnings.showwarning = _show_warning
        warnings.filterwarnings("default", category=ShaderWarning)  # (once per location)
        try:
            checkpoint("start")
            return fn(*args, **kwargs)
        except KeyboardInterrupt:
            _interrupted(fn.__name__, kwargs.get("out"), started)
        except ShaderError as exc:
            click.echo(str(exc), err=True)
            sys.exit(EXIT_SHADER)
        except (DeviceError, DeviceMemoryError) as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(EXIT_DEVICE)
        except KernelBuildError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(EXIT_BUILD)
        except ProtocolError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(EXIT_CONFIG)
        except BrokenPipeError:  # the reader went away (clbl check | head): nothing to say
            sys.stderr = open(os.devnull, "w")
            sys.exit(EXIT_OUTPUT)
        except (ImageError, OSError) as exc:
            # the output folder is checked first (prepare_output); this is the disk filling
            # up or the folder vanishing meanwhile
            click.echo(f"error: {exc}", err=True)
            sys.exit(EXIT_OUTPUT)
        except (click.ClickException, click.exceptions.Exit, click.exceptions.Abort):
            raise  # (click's own: a usage error, an exit code)
        except Exception as exc:  # noqa: BLE001 (a bug: said so, its traceback kept)
            _internal_error(fn.__name__, exc, kwargs.get("out"))
            sys.exit(EXIT_INTERNAL)
        finally:  # (also on the sys.exit above: what this command wrote, for the next one)
            record_outputs()

    return wrapper


_default_showwarning = warnings.showwarning


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """A shader's warning located as its errors are (file:line:col, the line, a caret)."""
    if isinstance(message, ShaderWarning):
        click.echo(str(message), err=True)
    else:
        _default_showwarning(message, category, filename, lineno, file, line)


def _internal_error(command: str, exc: Exception, out) -> None:
    """A failure that is clbl's, not the input's: one line saying so, and the traceback in
    OUT/traceback.txt (beside what the command had written), else in the temporary folder."""
    import tempfile
    import traceback

    text = "".join(traceback.format_exception(exc))
    folder = Path(out) if out is not None and Path(out).is_dir() else Path(tempfile.gettempdir())
    target = folder / ("traceback.txt" if folder != Path(tempfile.gettempdir())
                       else f"clbl-{command}-{os.getpid()}-traceback.txt")
    try:
        target.write_text(text)
        kept = f"; its traceback is in {target}"
    except OSError:
        kept = ""
    click.echo(f"internal error: clbl {command} failed ({type(exc).__name__}: {exc}). This is a "
               f"bug in clbl, not in the input{kept}; please report it with the input",
               err=True)


def _interrupted(command: str, out, started: float) -> None:
    """Ctrl-C in a command that does not mark its own result (search, run and sweep do): its
    metrics.json marked "interrupted" (the one it wrote in this run, or a new one saying what
    stopped, in a folder made for it if need be), one line, exit 130.  A folder this command had
    not begun to write keeps the previous command's results as they were."""
    import json

    from clbl import jsontext
    from clbl.interrupt import EXIT_INTERRUPTED, sigint_ignored
    from clbl.io.outdir import prepared

    where = ""
    if isinstance(out, Path):
        path = out / "metrics.json"
        with sigint_ignored():
            try:
                ours = prepared(out) or not path.exists()
                if ours:
                    out.mkdir(parents=True, exist_ok=True)
                    data = json.loads(path.read_text()) if path.exists() and \
                        path.stat().st_mtime >= started else {"command": command}
                    data["interrupted"] = True
                    path.write_text(jsontext.dumps(data, indent=2))
                    where = f"; {path} is marked interrupted"
                else:
                    where = f" before it wrote anything; {out} holds the previous results"
            except (OSError, ValueError):
                pass
    click.echo(f"interrupted: clbl {command} stopped{where}", err=True)
    sys.exit(EXIT_INTERRUPTED)


SIZE_HELP = "Image size WxH, or N for N×N."


def _size(text: str, option: str = "--size", limit: int | None = None) -> tuple[int, int]:
    """WxH, or N for a square N×N (as clbl search's --size and the YAML's scene.size take it)."""
    parts = text.lower().split("x")
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise click.BadParameter(f"expected WxH such as 256x256 (or 256 for a square), got "
                                 f"{text!r}", param_hint=option)
    w, h = (int(p) for p in parts)
    if w <= 0 or h <= 0:
        raise click.BadParameter(f"width and height must be positive, got {text!r}",
                                 param_hint=option)
    if limit is not None and max(w, h) > limit:
        raise click.BadParameter(f"width and height must be 1 to {limit}, got {text!r}",
                                 param_hint=option)
    return w, h


def _source_options(fn):
    """The options that say how a shader's source is read (docs/conventions.md); the command
    gets them as one ``source`` (a clbl.lang.conventions.SourceOptions)."""
    options = [
        click.option("--convention", type=click.Choice(list(CONVENTIONS)),
                     help="How the shader's entry and inputs are read; detected when left out "
                          "(clbl check names it)."),
        click.option("--entry", metavar="NAME", help="The entry function (for a library or "
                     "node function: the function whose value is the colour)."),
        click.option("--output", "output_param", metavar="NAME",
                     help="For --entry functions writing out parameters: the one that is the "
                          "colour (default: the first)."),
        click.option("-D", "--define", "defines", multiple=True, metavar="NAME[=VALUE]",
                     help="A preprocessor macro, as glslangValidator -D takes it (repeatable)."),
        click.option("-I", "--include", "include_dirs", multiple=True, metavar="DIR",
                     type=click.Path(file_okay=False, exists=True, path_type=Path),
                     help="A directory #include searches after the including file's own "
                          "(repeatable)."),
        click.option("--uniform", "uniforms", multiple=True, metavar="NAME=VALUE",
                     help="A uniform's value, e.g. u_scale=4 or tint=1,0.5,0 (repeatable)."),
        click.option("--canvas", default=f"{DEFAULT_CANVAS[0]}x{DEFAULT_CANVAS[1]}",
                     show_default=True, metavar="WxH",
                     help="The canvas of pixel-coordinate shaders: iResolution = (W, H, 1), "
                          "fragCoord = uv / span * (W, H)."),
        click.option("--canvas-span", "span", type=_Finite(1e-3, 1e4),
                     default=DEFAULT_CANVAS_SPAN, show_default=True, metavar="UNITS",
                     help="Texture units of clbl's surfaces one canvas covers (also for "
                          "Godot's UV and three.js's vUv)."),
    ]

    @functools.wraps(fn)
    def wrapper(*args, convention, entry, output_param, defines, include_dirs, uniforms,
                canvas, span, **kwargs):
        return fn(*args, source=_read_options(convention, entry, output_param, defines,
                                              include_dirs, uniforms, canvas, span), **kwargs)

    for option in reversed(options):
        wrapper = option(wrapper)
    return wrapper


def _shown(u) -> str:
    """A uniform's value for people: the scene input it reads, or its components."""
    if u.value is None:
        return f"the scene's {u.input}"
    text = ", ".join(f"{v:g}" if isinstance(v, float) else str(v).lower() for v in u.value)
    return (text if len(u.value) == 1 else f"({text})") + f" ({u.source})"


def _read_options(convention, entry, output, defines, include_dirs, uniforms, canvas, span):
    from clbl.lang.conventions import SourceOptions, parse_uniform

    macros = {}
    for d in defines:
        name, sep, value = d.partition("=")
        macros[name] = value if sep else "1"
    values = {}
    for u in uniforms:
        try:
            name, value = parse_uniform(u)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--uniform") from None
        values[name] = value
    w, h = _size(canvas, "--canvas", MAX_CANVAS)
    return SourceOptions(convention, entry, output, values, (w, h), macros, tuple(include_dirs),
                         span)


_geometry_option = click.option(
    "--geometry", type=click.Choice(GEOMETRIES), default="plane", show_default=True,
    help="Surface under the views: the plane, or a sphere or hyperboloid filling the frame "
         "(docs/geometry.md).")


def _views(name: str, size: str, channels: int = 3, methods: int = 3, geometry: str = "plane"):
    """The views of ``name`` at ``size`` on ``geometry``, refused (before any work) when
    ``methods`` renders of ``channels`` channels would not fit in memory."""
    from clbl.protocol import ProtocolError, check_memory
    from clbl.scene import quadric_fits, view_set
    from clbl.scene.views import UnknownViewSetError, with_scene

    w, h = _size(size)
    try:
        views = with_scene(view_set(name, w, h), geometry)
    except UnknownViewSetError as exc:
        raise click.BadParameter(str(exc), param_hint="--views") from None
    for view in views:
        problem = quadric_fits(view)
        if problem:
            raise click.BadParameter(problem, param_hint="--geometry")
    try:
        check_memory(views, channels, methods)
    except ProtocolError as exc:
        raise click.BadParameter(str(exc), param_hint="--size") from None
    return views


def _output(out: Path, fresh: bool = True) -> Path:
    """``-o OUT`` created and known writable before the work whose results go there, without
    the files the previous command into it wrote (``fresh``; a sweep resumes instead)."""
    from clbl.io import OutputError, prepare_output

    try:
        return prepare_output(out, fresh=fresh)
    except OutputError as exc:
        raise click.BadParameter(str(exc).removeprefix("-o "), param_hint="-o") from None


def _warn_nonfinite(ev, prefix: str = "") -> None:
    """A warning line per method with NaN or infinite pixels (also in metrics.json)."""
    from clbl.metrics.bands import describe_loss
    from clbl.metrics.nonfinite import describe

    for method, counts in ev.nonfinite.items():
        click.echo(describe(f"{prefix}{method}", counts), err=True)
    for method, losses in ev.contrast_loss.items():
        if losses:
            click.echo(describe_loss(f"{prefix}{method}", losses), err=True)


class _Finite(click.FloatRange):
    """A float range that also refuses NaN and infinity (which compare false to any bound,
    so a plain FloatRange lets them through)."""

    def convert(self, value, param, ctx):
        rv = super().convert(value, param, ctx)
        if not math.isfinite(rv):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return rv


def _baseline_spp(ctx, param, value):
    from clbl.protocol import MIN_SPP_BASELINE

    if value is not None and value < MIN_SPP_BASELINE:
        raise click.BadParameter(f"{value}: the supersampled baseline needs at least "
                                 f"{MIN_SPP_BASELINE} samples (one is the 1spp render itself)")
    return value


@click.group()
@click.version_option(package_name="clbl")
@click.option("--device", metavar="SPEC", help="OpenCL device, e.g. 'pocl' or 'nvidia:0' "
              "(default: $CLBL_DEVICE, else the system PoCL)")
def main(device):
    """clbl: automatic band-limiting of procedural shaders."""
    if device is not None:
        from clbl.device import DeviceError, parse_spec

        try:
            parse_spec(device)
        except DeviceError as exc:
            raise click.BadParameter(str(exc), param_hint="--device") from None
        os.environ["CLBL_DEVICE"] = device


@main.command()
@click.argument("shader", type=click.Path(dir_okay=False, path_type=Path))
@_source_options
@_guard
def check(shader, source):
    """Parse and type-check SHADER; name its convention and list its band-limiting
    candidate nodes."""
    from clbl.codegen.glsl import inputs_of
    from clbl.ir.mapper import uniforms_of
    from clbl.shader import HAND_NOTE, load

    s = load(shader, source)
    info = s.source
    assert info is not None  # load() keeps the source
    conv = info.choice.convention
    click.echo(f"{shader}: ok — {conv.name}: {conv.title}, entry {info.choice.author_entry}(); "
               f"{'RGB' if s.channels == 3 else 'grey'} output; {len(s.candidates)} candidate "
               "node(s)")
    written = set(re.findall(r"\w+", info.preprocessed.text))  # the names the author uses
    read = {u.name for u in uniforms_of(s.root)} | set(inputs_of(s.root))
    inputs = list(s.checked.inputs) + [
        f"{u.name} = {_shown(u)}" for u in info.uniforms.values()
        if u.name in read or (u.value is None and u.input in read and u.name in written)]
    click.echo(f"inputs: {', '.join(inputs) or 'none'}")
    if s.hand_antialiased:
        click.echo(f"note: {HAND_NOTE}")
    if conv.name not in ("clbl", "function"):
        w, h = source.canvas
        click.echo(f"canvas {w}x{h} over {source.span:g} texture units: pixel coordinates are "
                   f"uv / {source.span:g} * ({w}, {h}); scene time {DEFAULT_TIME} s")
    if s.candidates:
        click.echo(f"{'id':>4}  {'builtin':<11} {'line:col':<9} source")
        for c in s.candidates:
            text = c.span.shown_line().strip()
            where = f"{c.span.line}:{c.span.column}"
            if c.span.filename != str(shader):  # in an included file
                where = f"{c.span.filename}:{where}"
            covers = f"  ({c.builtin}: replaces {', '.join(map(str, c.covers))} at once)" \
                if c.covers else ""
            click.echo(f"{c.id:>4}  {c.builtin:<11} {where:<9} {text}{covers}")
    _note_kept_loops(s)
    _note_nonfinite(s)


def _note_kept_loops(s) -> None:
    """A note per source loop that stays a loop (docs/language.md): its body is left as it is."""
    from clbl.ir.loops import kept_loops

    for span, count, copies in kept_loops(s.root):
        times = f", {copies} copies" if copies > 1 else ""
        click.echo(f"note: the loop at {span.line}:{span.column} ({count} iterations{times}) "
                   "stays a loop: what it computes is band-limited where candidates read it, "
                   "not inside its body", err=True)


def _note_nonfinite(s) -> None:
    """A note when the shader itself computes NaN or infinity on clbl's views (numpy, at 48²):
    the metrics would count each such value as an error of 1."""
    from clbl.metrics.nonfinite import scene_nonfinite

    found = scene_nonfinite(s)
    if found is None:
        return
    share, first = found
    what = ""
    if first is not None:
        node, _ = first
        name = getattr(node, "fn", None) or getattr(node, "op", None) or type(node).__name__
        span = getattr(node, "span", None)
        at = f" at {span} ({span.shown_line().strip()})" if span is not None else ""
        what = f", the first from {name}{at}"
        if type(node).__name__ == "Const":  # (constants carry no span: the literal's warning)
            what = ", the first from a constant out of float's range (see the warnings above)"
    click.echo(f"note: the shader itself computes NaN or infinity on {share:.1%} of the paper "
               f"views' surface pixels{what}; clbl's metrics count each such value as an error "
               "of 1", err=True)


@main.command()
@click.argument("shader", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--spp", default=16, show_default=True,
              type=click.IntRange(max=MAX_SPP_BASELINE),
              callback=_baseline_spp,
              help="Samples per pixel of the supersampled baseline (at least 2).")
@click.option("--views", "view_name", default="paper", show_default=True,
              help="View set: paper or heldout.")
@click.option("--size", default="256x256", show_default=True, help=SIZE_HELP)
@_geometry_option
@click.option("--truth-spp", default=2048, show_default=True,
              type=click.IntRange(MIN_SPP_TRUTH, MAX_SPP_TRUTH))
@click.option("--sigma-px", default=0.5, show_default=True,
              type=_Finite(MIN_SIGMA_PX, MAX_SIGMA_PX),
              help="Std. dev. of the Gaussian pixel filter, in pixels.")
@click.option("--footprint", type=click.Choice(FOOTPRINT_CONVENTIONS), default="diagonal",
              show_default=True, help="Footprint width convention (l1: the paper's).")
@click.option("--baseline", type=click.Choice(list(BASELINES)), default="stratified",
              show_default=True, help="The --spp supersampler: fixed stratified offsets "
              "rotated per pixel, or independent random samples (the paper's); the other is "
              "rendered beside it.")
@_source_options
@click.option("-o", "--out", type=click.Path(file_okay=False, path_type=Path), required=True)
@_guard
def render(shader, spp, view_name, size, geometry, truth_spp, sigma_px, footprint, baseline,
           source, out):
    """Render SHADER at 1 spp, --spp and the ground truth; write images and metrics.json."""
    from clbl import api
    from clbl.protocol import Protocol, image_channels
    from clbl.report.outputs import write_images, write_json

    s = api.load(shader, source)
    views = _views(view_name, size, image_channels(s), geometry=geometry)
    protocol = Protocol(spp_truth=truth_spp, spp_baseline=spp, sigma_px=sigma_px,
                        footprint=footprint, baseline_kind=baseline)
    _output(out)
    ev = api.render(s, views, protocol=protocol)
    _warn_nonfinite(ev)
    if "truth" in ev.nonfinite:
        _note_nonfinite(s)
    write_images(ev, out)
    metrics = ev.metrics() | {"shader": str(shader), "view_set": view_name, "geometry": geometry,
                              "protocol": {"spp_truth": truth_spp, "spp_baseline": spp,
                                           "sigma_px": sigma_px, "footprint": footprint,
                                           "baseline": baseline}}
    write_json(out / "metrics.json", metrics)
    for k, v in ev.rmse.items():
        click.echo(f"RMSE {k:>12}: {v:.5f}")
    click.echo(f"wrote {out}/metrics.json")


def _replace_option(text: str):
    if text in ("all", "none"):
        return text
    ids = [x.strip() for x in text.split(",")]
    if not all(x.isdigit() for x in ids):
        # an empty list too: it would silently replace nothing, which 'none' says on purpose
        raise click.BadParameter(f"expected all, none or ids like 0,2,3 (see clbl check); "
                                 f"got {text!r}", param_hint="--replace")
    return sorted({int(x) for x in ids})


@main.command()
@click.argument("shader", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--replace", default="all", show_default=True,
              help="Candidate nodes to band-limit: all, none or ids (see clbl check).")
@click.option("--kernel", type=click.Choice(KERNEL_CHOICES), default=DEFAULT_KERNEL.value,
              show_default=True, callback=_kernel, help="Band-limiting kernel (variance-matched).")
@click.option("--widths", type=click.Choice(WIDTH_NAMES), default=DEFAULT_WIDTHS.value,
              callback=lambda ctx, param, value: Width.parse(value),
              show_default=True, help="How each replaced node's footprint width is estimated.")
@click.option("--samples", type=click.IntRange(SAMPLE_COUNTS[0], SAMPLE_COUNTS[-1]),
              default=None, help="Replaced nodes take the local sampling rule at this many "
                                 "points of their footprint instead of their closed form "
                                 "(docs/method.md §4.5).")
@click.option("--cells", is_flag=True, help="The whole shader by the cell rule on the lattices "
                                            "of cells it draws (value and gradient noise, a "
                                            "shape per cell: docs/method.md §4.6) instead of "
                                            "--replace.")
@click.option("--split", type=click.IntRange(SAMPLE_COUNTS[0], SAMPLE_COUNTS[-1]),
              default=None, help="The band-limited shader at this many points of the "
                                 "footprint, each point's closed forms under the rest of it "
                                 "(the split rule, docs/method.md §4.5).")
@click.option("--views", "view_name", default="paper", show_default=True)
@click.option("--size", default="256x256", show_default=True, help=SIZE_HELP)
@_geometry_option
@click.option("--footprint", type=click.Choice(FOOTPRINT_CONVENTIONS), default="diagonal",
              show_default=True)
@_source_options
@click.option("-o", "--out", type=click.Path(file_okay=False, path_type=Path), required=True)
@_guard
def bandlimit(shader, replace, kernel, widths, samples, cells, split, view_name, size, geometry,
              footprint, source, out):
    """Band-limit SHADER; write its source, OpenCL C, images and metrics.json."""
    from clbl import api
    from clbl.experiments.results import record_source
    from clbl.protocol import Protocol, evaluate, evaluation_methods, image_channels, speedup_name
    from clbl.render import ShaderProgram
    from clbl.report.html import write_report
    from clbl.report.outputs import write_images, write_json, write_text
    from clbl.shader import HAND_NOTE, load

    s = load(shader, source)
    variants = {}
    if s.hand_antialiased:  # compared as written ("hand") with clbl's of the pattern it smooths
        click.echo(HAND_NOTE, err=True)
        variants["hand"] = ShaderProgram(s.root)
        s = s.hand_removed()
    try:
        bl = api.bandlimit(s, "all" if cells else _replace_option(replace), kernel, widths,
                           samples, cells, split)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--cells" if cells else "--split" if split
                                 else "--replace") from None
    views = _views(view_name, size, image_channels(s), methods=evaluation_methods(1 + len(variants)),
                   geometry=geometry)
    _output(out)
    write_text(out / "bandlimited.glsl", bl.glsl())
    write_text(out / "bandlimited.cl", bl.opencl())
    protocol = Protocol(footprint=footprint)
    ev = evaluate(s, views, protocol, variants={"bl": ShaderProgram(bl.root)} | variants)
    _warn_nonfinite(ev)
    images = write_images(ev, out)
    write_report([ev], {ev.shader: images}, out, f"{shader}: band-limited by clbl")
    metrics = cast("dict[str, Any]", ev.metrics() | {
        "shader": str(shader), "view_set": view_name, "geometry": geometry, "kernel": kernel,
        "widths": widths, "replaced": list(bl.replaced), "samples": samples, "split": split,
        "fallback_rule": "cells" if cells else None})  # a JSON object
    metrics |= record_source(out, shader, s)  # so that clbl export reloads this very shader
    write_json(out / "metrics.json", metrics)
    for k, v in ev.rmse.items():
        click.echo(f"RMSE {k:>12}: {v:.5f}")
    speedup = metrics["time_ratio"][speedup_name(ev.spp_baseline, "bl")]
    click.echo(f"time {ev.baseline} / bl: {speedup:.1f}x")
    _echo_equal_cost(metrics.get("equal_cost", {}))
    click.echo(f"wrote {out}/metrics.json, index.html, bandlimited.glsl, bandlimited.cl")


def _echo_equal_cost(entries: dict, where: str = "") -> None:
    """One line per band-limited method: its cost and the supersampler of that cost."""
    def ratio(value) -> str:  # (over a supersampler that is exact: no ratio)
        return f"{value:.2f}x" if value is not None and math.isfinite(value) else "undefined"

    for m, e in entries.items():
        if m not in ("bl", "hand"):
            continue
        flip = "" if e["flip_ratio"] is None else f", FLIP {ratio(e['flip_ratio'])}"
        capped = " (capped)" if e["capped"] else ""
        click.echo(f"equal cost{where}: {m} costs {e['cost']:.1f} one-sample shades; "
                   f"{e['spp']}-spp supersampling{capped} RMSE {e['rmse_supersampled']:.5f}, "
                   f"{m} {e['rmse']:.5f} ({ratio(e['rmse_ratio'])}{flip})")


def _search_widths(value: str) -> list[Width]:
    names = [v.strip() for v in value.split(",")]
    unknown = [n for n in names if n not in SEARCH_WIDTHS]
    if unknown or len(set(names)) != len(names):
        raise click.BadParameter(f"{value!r}: give distinct names among "
                                 f"{', '.join(SEARCH_WIDTHS)}, comma-separated")
    return [Width(n) for n in names]


@main.command()
@click.argument("shader", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--preset", "preset_name", type=click.Choice(list(PRESETS)), default="quick",
              show_default=True, help="Search budget (paper: Dorn et al.'s).")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0))
@click.option("--kernel", type=click.Choice(KERNEL_CHOICES), default=DEFAULT_KERNEL.value,
              callback=_kernel,
              show_default=True)
@click.option("--objectives", type=click.Choice(["error", "error,cost"]), default="error",
              show_default=True, help="error,cost also reports the error x cost Pareto front.")
@click.option("--size", default=256, show_default=True, type=click.IntRange(16, 4096),
              help="Size of the evaluation views (the search trains smaller, see presets).")
@click.option("--widths", "search_widths", default=",".join(DEFAULT_SEARCH),
              show_default=True,
              callback=lambda ctx, param, value: _search_widths(value),
              help="Comma-separated choices the search may give each replaced node: width "
                   f"models and the local sampling rule, of {', '.join(SEARCH_WIDTHS)} "
                   "(docs/moments.md, docs/method.md §4.5).")
@click.option("--width-choice", type=click.Choice(MODEL_CHOICES), default=DEFAULT_MODEL_CHOICE,
              show_default=True,
              help="With several --widths: a model per replaced node, or one for the whole "
                   "shader (docs/moments.md).")
@_geometry_option
@_source_options
@click.option("-o", "--out", type=click.Path(file_okay=False, path_type=Path), required=True)
@_guard
def search(shader, preset_name, seed, kernel, objectives, size, search_widths, width_choice,
           geometry, source, out):
    """Search which nodes of SHADER to band-limit and fit their widths.  Ctrl-C keeps
    the best found so far (metrics.json says "interrupted": true; exit status 130)."""
    from clbl.experiments.config import ConfigError
    from clbl.experiments.run import search_config
    from clbl.protocol import evaluation_methods, image_channels
    from clbl.shader import load

    s = load(shader, source)
    for views in ("paper", "heldout"):  # the final evaluation's
        _views(views, f"{size}x{size}", image_channels(s), geometry=geometry,
               methods=evaluation_methods(3 + bool(s.hand_antialiased)))
    try:
        config = search_config(shader, source, preset_name, seed, kernel, objectives.split(","),
                               size, search_widths, geometry, width_choice)
    except ConfigError as exc:  # options that each pass but not together
        option = "--" + exc.key.rsplit(".", 1)[-1].replace("_", "-")
        raise click.BadParameter(exc.message, param_hint=option) from None
    _output(out)
    _run_experiment(config, out)


def _run_experiment(config, out: Path) -> None:
    """Run an experiment into OUT and say how it went; interrupted, exit EXIT_INTERRUPTED."""
    from clbl.experiments.run import describe_interrupted, run_experiment
    from clbl.interrupt import EXIT_INTERRUPTED
    from clbl.metrics.bands import describe_loss
    from clbl.metrics.nonfinite import describe
    from clbl.protocol import baseline_name, speedup_name

    try:
        data = run_experiment(config, out)
    except KeyboardInterrupt:  # before its output folder existed: nothing to keep
        click.echo("interrupted before the run started; nothing written", err=True)
        sys.exit(EXIT_INTERRUPTED)
    for key, where in (("nonfinite", "training "), ("nonfinite_heldout", "held-out ")):
        for method, counts in data.get(key, {}).items():
            click.echo(describe(f"{where}{method}", counts), err=True)
    for key, where in (("contrast_loss", "training "), ("contrast_loss_heldout", "held-out ")):
        for method, losses in data.get(key, {}).items():
            click.echo(describe_loss(method, losses, where), err=True)
    fallback = data.get("search", {}).get("fallback")
    if fallback:
        click.echo(f"note: the searched result {fallback['reason']}: the result is "
                   f"{describe_fallback(fallback.get('rule', 'local'), fallback['samples'])}",
                   err=True)
    elif data.get("search", {}).get("rejected_for_contrast") and not data.get("chosen"):
        click.echo("note: every fitted result lost the pattern where the shader itself shows "
                   "it: the shader is returned as it is (no node replaced)", err=True)
    held = data.get("rmse_heldout", {})
    flip, flip_held = data.get("flip", {}), data.get("flip_heldout", {})
    for k, v in data.get("rmse", {}).items():
        click.echo(f"RMSE {k:>11}: train {v:.5f}" + (f"  held-out {held[k]:.5f}" if k in held
                                                     else "")
                   + (f"   FLIP train {flip[k]:.4f}" if k in flip else "")
                   + (f"  held-out {flip_held[k]:.4f}" if k in flip_held else ""))
    spp = data.get("spp_baseline")
    speedup = data.get("time_ratio", {}).get(speedup_name(spp, "bl")) if spp else None
    if speedup and spp:
        result = (describe_fallback(data["fallback_rule"] or "local", data["local_samples"],
                                    data.get("fade_scale") or 1.0)
                  if data.get("fallback_rule") or data.get("local_samples")
                  else f"chosen nodes {data['chosen']}")
        click.echo(f"{result}; search {data['search']['wall_s']:.1f} s; "
                   f"time {baseline_name(spp)} / bl: {speedup:.1f}x")
    _echo_equal_cost(data.get("equal_cost", {}), " (training)")
    _echo_equal_cost(data.get("equal_cost_heldout", {}), " (held-out)")
    if data.get("interrupted"):
        click.echo(f"{describe_interrupted(data)}; wrote {out / 'metrics.json'} marked "
                   '"interrupted": true', err=True)
        sys.exit(EXIT_INTERRUPTED)
    report = out / "index.html"
    click.echo(f"report: {report.resolve()}" if report.exists() else f"wrote {out}/metrics.json")


def _result_shader(source: Path, replace, kernel, widths, options):
    """The band-limited shader (clbl.api.BandLimited) of a result directory (see
    clbl.experiments.results) or of a shader file band-limited by the options."""
    from clbl import api
    from clbl.experiments.results import ResultError

    if source.is_dir():
        try:
            loaded = api.load_result(source)
        except ResultError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(EXIT_CONFIG)
        for note in loaded.notes:
            click.echo(note, err=True)
        return loaded
    try:
        return api.bandlimit(api.load(source, options), _replace_option(replace), kernel, widths)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--replace") from None


@main.command()
@click.argument("path", metavar="SOURCE", type=click.Path(exists=True, path_type=Path))
@click.option("--replace", default="all", show_default=True,
              help="For a shader file: candidate nodes to band-limit.")
@click.option("--kernel", type=click.Choice(KERNEL_CHOICES), default=DEFAULT_KERNEL.value,
              callback=_kernel,
              show_default=True)
@click.option("--widths", type=click.Choice(WIDTH_NAMES), default=DEFAULT_WIDTHS.value,
              callback=lambda ctx, param, value: Width.parse(value),
              show_default=True)
@_source_options
@click.option("--target", "targets", type=click.Choice([*TARGET_NAMES, "all"]), default=("all",),
              multiple=True, show_default=True,
              help="What to write (repeatable): source (the shader's own convention: a "
                   "Shadertoy Image tab, a fragment shader with its uniforms, a .gdshader, ...), "
                   "GLSL (330 core, ES 300, Shadertoy plane demo), HLSL (include and pixel "
                   "shader), WGSL (functions and fragment).")
@click.option("-o", "--out", type=click.Path(file_okay=False, path_type=Path), required=True)
@_guard
def export(path, replace, kernel, widths, source, targets, out):
    """Export shaders from a result directory (clbl search/run/bandlimit) or SHADER.glsl:
    the band-limited shader in the convention its source came in, and shade_bl(uv, sigma, ...)
    with an entry computing sigma from screen-space derivatives in GLSL, HLSL and WGSL
    (docs/architecture.md: using the exports in an engine); every file is validated first
    (glslangValidator for GLSL and HLSL, naga for WGSL) and nothing is written if one fails."""
    from clbl import api
    from clbl.export.validate import ExportError, check_all
    from clbl.report.outputs import write_text

    chosen = EXPORT_TARGETS if "all" in targets else tuple(t for t in EXPORT_TARGETS
                                                           if t.value in targets)
    bl = _result_shader(path, replace, kernel, widths, source)
    try:
        files = api.export(bl, chosen, validate=False)
        checked = check_all(files, bl.shader.source)
    except (ExportError, ValueError) as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_BUILD)
    _output(out)
    for name, text in files.items():
        write_text(out / name, text)
    click.echo(f"validated: {', '.join(checked)}")
    click.echo(f"wrote {', '.join(str(out / n) for n in files)}")


def _load_config(path: Path):
    """An experiment or a sweep config; a ConfigError prints FILE:LINE: KEY: message."""
    from clbl.experiments.config import ConfigError, SweepConfig, load_config

    try:
        config = load_config(path)
    except ConfigError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_CONFIG)
    return ("sweep" if isinstance(config, SweepConfig) else "experiment"), config


def _sweep(config, out: Path, scheduler, workers, rerun_changed: bool = False):
    from clbl.experiments.config import expand
    from clbl.experiments.sweep import SweepError, collect, interrupted_message, run_sweep
    from clbl.experiments.sweep_pool import scheduler_address
    from clbl.interrupt import EXIT_INTERRUPTED
    from clbl.report.suite import write_suite_report

    try:
        jobs = expand(config)
        if scheduler is not None:  # (a bad address makes no folder)
            scheduler_address(scheduler)
        _output(out, fresh=False)
        summary = run_sweep(jobs, out, workers=workers or config.workers, scheduler=scheduler,
                            rerun_changed=rerun_changed)
    except SweepError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_CONFIG)
    except KeyboardInterrupt:
        click.echo(interrupted_message(out), err=True)
        sys.exit(EXIT_INTERRUPTED)
    try:
        report = write_suite_report(collect(out), out, f"clbl sweep: {config.name}")
    except KeyboardInterrupt:
        click.echo(f"interrupted while writing the report: all {len(summary.jobs)} jobs are "
                   f"kept (see {out / 'sweep.json'}); run the sweep again to write it", err=True)
        sys.exit(EXIT_INTERRUPTED)
    click.echo(f"jobs: {summary.done} done, {summary.skipped} already finished, "
               f"{summary.failed} failed")
    click.echo(f"report: {report.resolve()}")
    if summary.failed:
        sys.exit(1)


@main.command()
@click.argument("config", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--out", type=click.Path(file_okay=False, path_type=Path),
              help="Output directory (default: out/<name>).")
@_guard
def run(config, out):
    """Run an experiment (or a sweep) described by a YAML file, end to end.  A sweep's
    finished jobs are kept, and rerun where their config has changed."""
    kind, cfg = _load_config(config)
    if kind == "sweep":
        _sweep(cfg, out or Path("out") / cfg.name, None, None, rerun_changed=True)
        return
    _run_experiment(cfg, _output(out or Path("out") / cfg.name))


@main.command()
@click.argument("config", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--scheduler", metavar="ADDRESS",
              help="Run on a Dask distributed cluster, e.g. tcp://127.0.0.1:8786 (clbl[dist]).")
@click.option("--workers", type=click.IntRange(1, MAX_WORKERS),
              help="Local worker processes.")
@click.option("-o", "--out", type=click.Path(file_okay=False, path_type=Path),
              help="Output directory (default: out/<sweep name>).")
@click.option("--rerun-changed", is_flag=True,
              help="Rerun finished jobs whose config has changed (else that is an error).")
@_guard
def sweep(config, scheduler, workers, out, rerun_changed):
    """Run a sweep (shaders x options x seeds) resumably; finished jobs are skipped."""
    kind, cfg = _load_config(config)
    if kind != "sweep":
        raise click.UsageError(f"{config} is an experiment, not a sweep; use clbl run")
    _sweep(cfg, out or Path("out") / cfg.name, scheduler, workers, rerun_changed)


@main.command()
@click.option("--shaders", "shader_dir", default="shaders", show_default=True,
              type=click.Path(file_okay=False, path_type=Path))
@click.option("--size", default="256x256", show_default=True, help=SIZE_HELP)
@click.option("--kernel", type=click.Choice(KERNEL_CHOICES), default=DEMO_KERNEL,
              callback=_kernel,
              show_default=True, help="Kernel of the band-limited shaders shown.")
@click.option("--widths", type=click.Choice(WIDTH_NAMES), default=DEMO_WIDTHS,
              callback=lambda ctx, param, value: Width.parse(value),
              show_default=True)
@click.option("-o", "--out", default="out/demo", show_default=True,
              type=click.Path(file_okay=False, path_type=Path))
@_guard
def demo(shader_dir, size, kernel, widths, out):
    """Render every example shader (ground truth, 1 spp, 16 spp, band-limited with
    every candidate replaced) and write OUT/index.html."""
    from rich.progress import Progress

    from clbl.bandlimit.transform import bandlimit as transform
    from clbl.export.gl import GLRenderer
    from clbl.metrics import count_nonfinite, rmse, rmse_per_view
    from clbl.protocol import evaluate, evaluation_methods
    from clbl.render import ShaderProgram
    from clbl.report.html import write_report
    from clbl.report.outputs import write_images, write_json
    from clbl.shader import load

    paths = sorted(shader_dir.glob("*.glsl"))
    if not paths:
        raise click.UsageError(f"no .glsl files in {shader_dir}")
    views = _views("paper", size, methods=evaluation_methods(2))  # bl, and bl_gl beside it
    shaders = [load(path) for path in paths]  # a bad shader stops the demo before any render
    _output(out)
    gl = GLRenderer()
    evals, images = [], {}
    with Progress(transient=True) as progress:
        task = progress.add_task("rendering", total=len(paths))
        for shader in shaders:
            progress.update(task, description=f"rendering {shader.name}")
            root = transform(shader.root, "all", kernel, widths).root
            ev = evaluate(shader, views, variants={"bl": ShaderProgram(root)})
            # the exported GLSL of the same shader, rendered by OpenGL (Mesa, EGL)
            gl_images = gl.render(root, views, "analytic")
            ev.images["bl_gl"] = gl_images
            ev.rmse["bl_gl"] = rmse(gl_images, ev.images["truth"])
            ev.rmse_per_view["bl_gl"] = rmse_per_view(gl_images, ev.images["truth"])
            gl_nonfinite = count_nonfinite(gl_images)
            if gl_nonfinite.pixels:
                ev.nonfinite["bl_gl"] = gl_nonfinite.as_dict([v.name for v in views])
            _warn_nonfinite(ev, f"{ev.shader}: ")
            images[ev.shader] = write_images(ev, out / ev.shader)
            write_json(out / ev.shader / "metrics.json", ev.metrics())
            evals.append(ev)
            progress.advance(task)
    for ev in evals:
        click.echo(f"{ev.shader:<10} RMSE 1spp {ev.rmse['1spp']:.4f}  {ev.baseline} "
                   f"{ev.rmse[ev.baseline]:.4f}  bl {ev.rmse['bl']:.4f}")
    report = write_report(evals, images, out, "clbl demo: ground truth, 1 spp, 16 spp and "
                          f"band-limited ({kernel} kernel, {widths} widths, all nodes replaced; "
                          "bl_gl: its GLSL export rendered by OpenGL)")
    click.echo(f"report: {report.resolve()}")


def entry() -> None:
    """The ``clbl`` command.  Once Ctrl-C has stopped it (its result written and marked), the
    process ends without running native destructors: PoCL's and Mesa's worker threads may
    still be inside a kernel or a build, and LLVM's static destructors under them made the exit
    abort or segfault (1 Ctrl-C in 12 in ``clbl demo``)."""
    from clbl.interrupt import EXIT_INTERRUPTED

    try:
        main()
    except SystemExit as exc:
        if exc.code == EXIT_INTERRUPTED:
            for stream in (sys.stdout, sys.stderr):
                with contextlib.suppress(Exception):
                    stream.flush()
            os._exit(EXIT_INTERRUPTED)
        raise


if __name__ == "__main__":
    entry()
