"""Result directories are self-contained: the shader a result was made from is copied
into it (``source/<file name>``), its sha256 recorded in metrics.json, and a result is
reloaded from that copy — never from the path the shader had where the run started,
which from elsewhere names nothing or another file.

:func:`record_source` makes the copy when a run starts; :func:`load_result` turns a
result directory (``clbl search``, ``clbl run``, a sweep job, ``clbl bandlimit``) back
into its band-limited shader, refusing with a one-line :class:`ResultError` a copy that
does not match its hash or a metrics.json whose chosen nodes, coefficients, kernel or
widths are not what that shader takes.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clbl.bandlimit.local import SAMPLE_COUNTS
from clbl.bandlimit.primitives import FLT_MAX as FLOAT32_MAX, KERNELS
from clbl.bandlimit.transform import (OF_RESULT, bandlimit, candidates, coefficient_count,
                                      fitted, FALLBACK_RULES, cell_shader, fallback_shader,
                                      scaled_models, split_shader)
from clbl.bandlimit.widths import CHOICES as NAMED_WIDTHS
from clbl.bandlimit.widths import DEFAULT_WIDTHS
from clbl.bandlimit.widths import SEARCHABLE as SEARCH_WIDTHS
from clbl.report.outputs import write_bytes
from clbl.lang.conventions import CONVENTIONS, MAX_CANVAS, SourceOptions
from clbl.scene.inputs import DEFAULT_CANVAS, DEFAULT_CANVAS_SPAN
from clbl.shader import Shader, load
from clbl.source.errors import ShaderError

SOURCE_DIR = "source"
METRICS_FILE = "metrics.json"
# Width models a bandlimit result may name (NAMED_WIDTHS); linear widths come with fitted
# coefficients.


class ResultError(ValueError):
    """A result directory that cannot be reloaded; the message is one line naming the file."""


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def record_source(out: Path, shader_path: Path, shader: Shader) -> dict:
    """Copy the shader file into ``out/source/``, with how it was read; the metrics.json
    fields that record it.  A shader that includes files, or was read with -D macros, is also
    kept as the preprocessor made it (``shader_preprocessed``), which is what is reloaded."""
    shader_path = Path(shader_path)
    data = shader_path.read_bytes()
    copy = Path(SOURCE_DIR) / shader_path.name
    write_bytes(Path(out) / copy, data)
    src = shader.source
    if src is None:  # (a shader made by load or from_source has its source)
        raise ValueError(f"{shader.name}: no source to record")
    fields = {"shader_copy": copy.as_posix(), "shader_sha256": sha256(data),
              "source_options": {
                  "convention": src.convention, "entry": src.choice.author_entry,
                  "output": src.options.output,
                  "uniforms": {k: list(v) for k, v in src.options.uniforms.items()},
                  "canvas": list(src.options.canvas), "canvas_span": src.options.span}}
    if src.preprocessed.includes or src.options.defines:
        flat = preprocessed_text(src.preprocessed).encode()
        name = Path(SOURCE_DIR) / f"{shader_path.stem}.preprocessed{shader_path.suffix}"
        write_bytes(Path(out) / name, flat)
        fields["shader_preprocessed"] = {"file": name.as_posix(), "sha256": sha256(flat)}
    return fields


def preprocessed_text(pre) -> str:
    """What the preprocessor made, as a file that reads the same (its #version and
    #extension lines first)."""
    head = [pre.version.line] if pre.version.explicit else []
    head += [f"#extension {n} : {b}" for n, b in pre.extensions]
    return "\n".join(head + [pre.text])


@dataclass
class LoadedResult:
    shader: Shader
    root: Any  # the band-limited IR
    notes: list[str] = field(default_factory=list)  # what the user should know (old results)


def load_result(directory: Path) -> LoadedResult:
    """The band-limited shader of a result directory, checked against what it records."""
    directory = Path(directory)
    metrics = _metrics(directory)
    check = _Checker(directory / METRICS_FILE, metrics)
    if metrics.get("interrupted") and metrics.get("genome") is None and "replaced" not in metrics:
        raise ResultError(f"{check.path}: the run was interrupted before any result was found "
                          "(\"interrupted\": true, no genome); nothing to export")
    shader, notes = _shader(directory, check)
    kernel = check.one_of("kernel", KERNELS)
    rule = metrics.get("fallback_rule")
    if rule not in (None, *FALLBACK_RULES):
        check.fail("fallback_rule", f"expected one of {', '.join(FALLBACK_RULES)} or null, got "
                                    f"{_short(rule)}")
    fade = metrics.get("fade_scale")
    if fade is not None and (rule != "faded" or type(fade) not in (int, float)
                             or not 0.0 < fade < math.inf):
        check.fail("fade_scale", "expected a positive number with fallback_rule \"faded\", "
                                 f"or null, got {_short(fade)}")
    if rule == "cells":  # a search's fallback to the cell rule
        try:
            root = cell_shader(shader.root, kernel).root
        except ValueError as exc:
            check.fail("fallback_rule", str(exc))
        return LoadedResult(shader, _split(check, root, None, metrics.get("split"), kernel),
                            notes)
    k = _points(check, "local_samples", metrics.get("local_samples"))
    if k is not None and rule not in OF_RESULT:  # a search's fallback (clbl.ga.search)
        try:
            return LoadedResult(shader, fallback_shader(shader.root, rule or "local", k,
                                                        kernel, fade=float(fade or 1.0)).root,
                                notes)
        except ValueError as exc:
            check.fail("local_samples", str(exc))
    if "coefficients" in metrics:  # search, run or sweep job: fitted linear widths
        chosen = check.sites("chosen", shader)
        # every width has a scaled term per model among the search's widths but dataflow
        widths = metrics.get("search_widths", [DEFAULT_WIDTHS.value])
        if not isinstance(widths, list) or not widths or not all(
                w in SEARCH_WIDTHS for w in widths):
            check.fail("search_widths", f"expected a list of {', '.join(SEARCH_WIDTHS)}, got "
                                        f"{_short(widths)}")
        scaled = scaled_models(widths)
        coefficients = check.coefficients(chosen, shader, 3 + len(scaled))
        samples = _sampled(check, metrics.get("sampled", {}), chosen)
        root = fitted(shader.root, chosen, kernel, coefficients, scaled=scaled,
                      samples=samples).root
        return LoadedResult(shader, _split(check, root, rule, k, kernel), notes)
    if "replaced" in metrics:  # clbl bandlimit
        replaced = check.sites("replaced", shader)
        widths = check.one_of("widths", NAMED_WIDTHS)
        points = _points(check, "samples", metrics.get("samples"))  # (bandlimit --samples)
        root = bandlimit(shader.root, replaced, kernel, widths, points).root
        return LoadedResult(shader, _split(check, root, None, metrics.get("split"), kernel),
                            notes)
    raise ResultError(f"{check.path}: neither 'coefficients' (clbl search, run) nor 'replaced' "
                      "(clbl bandlimit): not a clbl result")


def _split(check, root, rule, k, kernel):
    """``root`` split between k points and its closed forms where ``rule`` (a search's
    fallback_rule) is a rule of the result, or where ``clbl bandlimit --split`` recorded k."""
    if rule not in OF_RESULT and k is None:
        return root
    key = "local_samples" if rule in OF_RESULT else "split"
    k = _points(check, key, k, optional=False)
    try:
        return split_shader(root, k, kernel).root
    except ValueError as exc:
        check.fail(key, str(exc))


def _sampled(check, value, chosen) -> dict[int, int]:
    """``sampled`` of a search result: chosen site (a string key) -> the local sampling rule's
    points."""
    if not isinstance(value, dict):
        check.fail("sampled", f"expected an object of site: points, got {_short(value)}")
    out = {}
    for key, k in value.items():
        if not (isinstance(key, str) and key.isdigit() and int(key) in chosen):
            check.fail("sampled", f"{_short(key)} is not a chosen site")
        out[int(key)] = _points(check, "sampled", k, optional=False, site=key)
    return out


def _points(check, key: str, value, optional: bool = True, site: str | None = None):
    """A recorded point count of the local sampling rule (SAMPLE_COUNTS), or None where the
    key may be null and is."""
    if value is None and optional:
        return None
    if type(value) is not int or value not in SAMPLE_COUNTS:
        check.fail(key, f"{f'site {site}: ' if site else ''}expected an integer from "
                        f"{SAMPLE_COUNTS[0]} to {SAMPLE_COUNTS[-1]}{' or null' if optional else ''}"
                        f", got {_short(value)}")
    return value


def _metrics(directory: Path) -> dict:
    path = directory / METRICS_FILE
    try:
        metrics = json.loads(path.read_bytes())
    except FileNotFoundError:
        raise ResultError(f"{directory} is not a clbl result directory: it has no "
                          f"{METRICS_FILE}") from None
    except OSError as exc:
        raise ResultError(f"{path}: cannot read it: {exc.strerror or exc}") from None
    except ValueError as exc:  # bad UTF-8 or JSON
        raise ResultError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(metrics, dict):
        raise ResultError(f"{path}: expected a JSON object, got {type(metrics).__name__}")
    return metrics


def _shader(directory: Path, check: _Checker) -> tuple[Shader, list[str]]:
    """The shader from the result's own copy (hash checked), or for a result from before
    copies were kept, from its recorded path when that still exists."""
    options = check.source_options()
    if "shader_copy" not in check.metrics:
        return _recorded_shader(directory, check, options)
    copy = _copy(directory, check, "shader_copy", check.string("shader_sha256"))
    if "shader_preprocessed" in check.metrics:
        recorded = check.get("shader_preprocessed")
        if not isinstance(recorded, dict):
            check.fail("shader_preprocessed", f"expected an object, got {_short(recorded)}")
        sub = _Checker(check.path, recorded)
        copy = _copy(directory, sub, "file", sub.string("sha256"))
    return load(copy, options), []


def _copy(directory: Path, check: _Checker, key: str, want: str) -> Path:
    name = check.string(key)
    copy = directory / name
    if Path(name).is_absolute() or ".." in Path(name).parts or not copy.is_file():
        raise ResultError(f"{check.path}: {key}: {name!r} is not a file inside {directory}")
    got = sha256(copy.read_bytes())
    if got != want:
        raise ResultError(f"{copy}: sha256 {got[:12]}... does not match {want[:12]}... "
                          f"recorded in {check.path}: the copy was changed after the run")
    return copy


def _recorded_shader(directory: Path, check: _Checker,
                     entry: SourceOptions) -> tuple[Shader, list[str]]:
    recorded = check.string("shader")
    path = Path(recorded)
    if not path.is_file():
        where = "" if path.is_absolute() else " (relative to where the run started)"
        raise ResultError(f"{directory} has no copy of its shader (made by an older clbl) and "
                          f"its recorded shader {recorded!r}{where} is not a file from here; "
                          "run clbl export from where the run started")
    note = (f"note: {directory} has no copy of its shader (made by an older clbl); loaded "
            f"{recorded} as recorded, unchecked: it may have changed since the run")
    try:
        shader = load(path, entry)
    except ShaderError as exc:  # (none of its text: the path is the result's word, unchecked)
        raise ResultError(f"{directory} has no copy of its shader and its recorded shader "
                          f"{recorded!r} is not one clbl reads ({type(exc).__name__}); a "
                          "result's metrics.json may have been changed") from None
    return shader, [note]


class _Checker:
    """Typed reads of metrics.json fields, each failure one line naming file and key."""

    def __init__(self, path: Path, metrics: dict):
        self.path, self.metrics = path, metrics

    def fail(self, key: str, message: str):
        raise ResultError(f"{self.path}: {key}: {message}")

    def get(self, key: str, default=None):
        if key not in self.metrics:
            if default is not None:
                return default
            self.fail(key, "missing")
        return self.metrics[key]

    def string(self, key: str, default: str | None = None) -> str:
        value = self.get(key, default)
        if not isinstance(value, str) or not value:
            self.fail(key, f"expected a non-empty string, got {value!r}")
        return value

    def source_options(self) -> SourceOptions:
        """How the result's shader was read (results from before conventions: its entry)."""
        if "source_options" not in self.metrics:
            return SourceOptions(convention="clbl", entry=self.string("entry", default="shade"))
        value = self.get("source_options")
        key = "source_options"
        if not isinstance(value, dict):
            self.fail(key, f"expected an object, got {_short(value)}")
        sub = _Checker(self.path, value)
        convention = sub.one_of("convention", CONVENTIONS)
        entry = sub.string("entry")
        output = value.get("output")
        if not entry.isidentifier() or (output is not None and not (
                isinstance(output, str) and output.isidentifier())):
            self.fail(key, f"entry and output must be GLSL names, got {entry!r}, {output!r}")
        uniforms = value.get("uniforms", {})
        if not isinstance(uniforms, dict) or not all(
                isinstance(v, list) and 1 <= len(v) <= 4 and all(
                    isinstance(x, (int, float, bool)) for x in v) for v in uniforms.values()):
            self.fail(f"{key}.uniforms", f"expected name -> list of numbers, got "
                                         f"{_short(uniforms)}")
        canvas = value.get("canvas", list(DEFAULT_CANVAS))
        if not (isinstance(canvas, list) and len(canvas) == 2 and all(
                _is_int(c) and 1 <= c <= MAX_CANVAS for c in canvas)):
            self.fail(f"{key}.canvas", f"expected [width, height], got {_short(canvas)}")
        span = value.get("canvas_span", DEFAULT_CANVAS_SPAN)
        if not (_is_number(span) and 1e-3 <= span <= 1e4):
            self.fail(f"{key}.canvas_span", f"expected a number of texture units, got "
                                            f"{_short(span)}")
        return SourceOptions(convention, entry, output, {k: tuple(v) for k, v in
                                                         uniforms.items()}, tuple(canvas),
                             span=float(span))

    def one_of(self, key: str, known) -> str:
        value = self.get(key)
        if value not in known:
            self.fail(key, f"unknown {value!r}; known: {', '.join(known)}")
        return value

    def sites(self, key: str, shader: Shader) -> list[int]:
        """Candidate node ids of ``shader``, each once."""
        value = self.get(key)
        if not isinstance(value, list) or not all(_is_int(v) for v in value):
            self.fail(key, f"expected a list of node ids, got {_short(value)}")
        known = candidates(shader.root, inner=True)  # explicit ids may name inner nodes
        unknown = sorted(set(value) - set(known))
        if unknown:
            self.fail(key, f"no candidate node(s) {unknown} in {shader.checked.filename}; "
                      f"candidates: {', '.join(map(str, known)) or 'none'}")
        if len(set(value)) != len(value):
            self.fail(key, f"repeats a node id: {value}")
        return sorted(value)

    def coefficients(self, chosen: list[int], shader: Shader,
                     stride: int = 3) -> dict[int, list[float]]:
        """One finite width coefficient block per chosen node, of the length it takes
        (``stride`` per component: 3 plus one per scaled width model of the search)."""
        value = self.get("coefficients")
        key = "coefficients"
        if not isinstance(value, dict):
            self.fail(key, f"expected an object of node id -> list of numbers, got "
                      f"{_short(value)}")
        ids = {}
        for k in value:
            if not (isinstance(k, str) and k.isdigit()):
                self.fail(key, f"key {k!r} is not a node id")
            ids[int(k)] = value[k]
        if set(ids) != set(chosen):
            self.fail(key, f"given for nodes {sorted(ids)}, but the chosen nodes are {chosen}")
        out = {}
        for site in chosen:
            block, here = ids[site], f"{key}.{site}"
            if not isinstance(block, list) or not all(_is_number(v) for v in block):
                self.fail(here, f"expected a list of numbers, got {_short(block)}")
            if not all(math.isfinite(v) and abs(v) <= FLOAT32_MAX for v in block):
                # (1e308 is finite in the JSON's float64 but infinite in the kernel's float32)
                self.fail(here, f"not a finite float32: {block}")
            want = coefficient_count(shader.root, site, stride)
            if len(block) != want:
                self.fail(here, f"node {site} takes {want} width coefficients, got {len(block)}")
            out[site] = [float(v) for v in block]
        return out


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
