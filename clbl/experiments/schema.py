"""The config schema: pydantic models of experiments and sweeps, and the checks they make.

Names (kernel, preset, view set, footprint convention, objective, width model, camera path) are
checked against the registries the code uses.  A failure inside a value raises :class:`_Nested`
to say which part is wrong; :mod:`clbl.experiments.loading` places every failure at its file,
dotted key and line as a :class:`ConfigError`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

from pydantic import (AfterValidator, BaseModel, ConfigDict, Field, Strict, TypeAdapter,
                      ValidationError, ValidationInfo, field_validator, model_validator)

from clbl.bandlimit.primitives import DEFAULT_KERNEL, KERNELS
from clbl.library.spec import Filter
from clbl.bandlimit.widths import DEFAULT_SEARCH, SEARCHABLE as SEARCH_WIDTHS  # the search's
from clbl.bandlimit.widths import DEFAULT_MODEL_CHOICE, MODEL_CHOICES, Width, check_choice
from clbl.ga.presets import PRESETS
from clbl.lang.conventions import CONVENTIONS, MAX_CANVAS, SourceOptions
from clbl.limits import (MAX_SIGMA_PX, MAX_SPP_BASELINE, MAX_SPP_TRUTH, MAX_WORKERS,
                         MIN_SIGMA_PX, MIN_SPP_TRUTH)
from clbl.scene.inputs import DEFAULT_CANVAS, DEFAULT_CANVAS_SPAN
from clbl.scene.sampling import BASELINES
from clbl.scene import FOOTPRINT_CONVENTIONS, GEOMETRIES, VIEW_SETS
from clbl.scene.paths import PATHS as CAMERA_PATHS

# The search's objectives; clbl.ga.search reads them as a tuple of these names.
OBJECTIVES = ("error", "cost")
# Jobs a sweep may have: each takes minutes, so more is a slip in the grid, and its
# planning alone (validated configs, statuses) would take minutes and gigabytes.
MAX_JOBS = 10_000

SHOWN_COLUMNS = 100  # of a long source line, around the error


class ConfigError(ValueError):
    """A config that cannot be used: ``FILE:LINE: KEY: MESSAGE``, then the line and a caret."""

    def __init__(self, path, key: str, line: int | None, message: str, *,
                 column: int | None = None, source: str | None = None):
        self.path, self.key, self.line, self.message = str(path), key, line, message
        self.column, self.source = column, source
        super().__init__(message)

    def __str__(self) -> str:
        where = f"{self.path}:{self.line}" if self.line else self.path
        head = f"{where}: {self.key}: {self.message}" if self.key else f"{where}: {self.message}"
        if self.source is None:
            return head
        # Tabs would throw the caret off; show each as one space, as the column counts them.
        line, column = self.source.replace(chr(9), " "), self.column or 0
        if len(line) > SHOWN_COLUMNS:  # a window around the caret, not a screenful
            start = max(0, min(column - SHOWN_COLUMNS // 2, len(line) - SHOWN_COLUMNS))
            line, column = line[start:start + SHOWN_COLUMNS], column - start
        return f"{head}\n    {line}\n    {' ' * column}^"

    def __reduce__(self):  # jobs run in other processes and send errors back
        return (type(self), (self.path, self.key, self.line, self.message),
                {"column": self.column, "source": self.source})


class _Nested(ValueError):
    """Raised inside a validator to say *which* part of its value is wrong."""

    def __init__(self, subpath: tuple, message: str, at_key: bool = False):
        super().__init__(message)
        self.subpath, self.message, self.at_key = tuple(subpath), message, at_key


# ---------------------------------------------------------------- field types

def _one_of(what: str, registry) -> AfterValidator:
    """A check against a registry, looked up at validation time (never copied)."""
    def check(name: str) -> str:
        if name not in registry:
            raise ValueError(f"unknown {what} {name!r}; known: {', '.join(registry)}")
        return name
    return AfterValidator(check)


def _resolved(value: Path, info: ValidationInfo, exists) -> tuple[Path | None, list[Path]]:
    """``value`` against the config file's directory first, then the current directory: the
    first candidate ``exists`` accepts (or None), and the directories looked in."""
    value = value.expanduser()
    base = (info.context or {}).get("base_dir")
    dirs = [Path(d).resolve() for d in (base, Path.cwd()) if d and not value.is_absolute()]
    for candidate in [d / value for d in dirs] or [value]:
        try:
            if exists(candidate):
                return candidate.resolve(), dirs
        except OSError as exc:  # a name the file system refuses (too long, a loop of links)
            raise ValueError(f"cannot look up '{value}': {exc.strerror}") from None
    return None, dirs


def _existing_file(value: Path, info: ValidationInfo) -> Path:
    found, dirs = _resolved(value, info, Path.is_file)
    if found is None:
        looked = f" (looked in {', '.join(dict.fromkeys(map(str, dirs)))})" if dirs else ""
        raise ValueError(f"file not found: '{value.expanduser()}'{looked}")
    return found


def _inside(name: str) -> str:
    """A name that becomes a directory under the output directory must stay inside it."""
    if "\0" in name or Path(name).is_absolute() or ".." in Path(name).parts:
        raise ValueError(f"name must be a relative name without '..' (it names a directory "
                         f"under the output directory); got {name!r}")
    if not Path(name).parts or any(not c.isprintable() for c in name):
        raise ValueError("name must name a directory under the output directory, not the "
                         f"directory itself, in printable characters; got {name!r}")
    if any(part != part.strip() or not part.strip() for part in Path(name).parts):
        raise ValueError("name must not begin or end a directory name with a space (a folder "
                         f"named ' ' is one nobody finds); got {name!r}")
    return name


def _identifier(name: str) -> str:
    if not name.isidentifier() or not name.isascii():
        raise ValueError(f"expected a GLSL name (letters, digits and '_'); got {name!r}")
    return name


def _existing_dir(value: Path, info: ValidationInfo) -> Path:
    """An include directory, resolved as a file is (_resolved)."""
    found, _ = _resolved(value, info, Path.is_dir)
    if found is None:
        raise ValueError(f"not a directory: '{value.expanduser()}'")
    return found


def _macro_value(value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise ValueError(f"a macro's value is text or a number, got {value!r}")
    text = str(value)
    if "\n" in text:
        raise ValueError("a macro's value must be one line")
    return text


def _distinct(what: str, registry) -> AfterValidator:
    """A non-empty list of names without repeats (each already checked against ``registry``)."""
    def check(names: list[str]) -> list[str]:
        if not names:
            raise ValueError(f"{what} must name at least one of: " + ", ".join(registry))
        if len(set(names)) != len(names):
            raise ValueError(f"{what} repeat a name: {names}")
        return names
    return AfterValidator(check)


def _with_error(names: list[str]) -> list[str]:
    if "error" not in names:
        raise ValueError(f"objectives must include 'error'; got {names}")
    if len(set(names)) != len(names):
        raise ValueError(f"objectives repeat a name: {names}")
    return names


File = Annotated[Path, Strict(False), AfterValidator(_existing_file)]
Directory = Annotated[Path, Strict(False), AfterValidator(_existing_dir)]
GLSLName = Annotated[str, Field(min_length=1, max_length=200), AfterValidator(_identifier)]
def _uniform_value(value: Any) -> Any:
    """A uniform's value: a number or true/false, or a list of 1 to 4 of them (a vector)."""
    items = value if isinstance(value, list) else [value]
    if not 1 <= len(items) <= 4 or not all(isinstance(v, (int, float, bool)) for v in items):
        raise ValueError(f"expected a number, true/false, or a list of 1 to 4 of them; got "
                         f"{value!r}")
    if not all(isinstance(v, bool) or math.isfinite(v) and abs(v) < 3.4e38 for v in items):
        raise ValueError(f"not a finite 32-bit number: {value!r}")
    return value


UniformValue = Annotated[Any, AfterValidator(_uniform_value)]
Name = Annotated[str, Field(min_length=1), AfterValidator(_inside)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]  # .inf passes gt=0
Objectives = Annotated[list[Annotated[str, _one_of("objective", OBJECTIVES)]],
                       AfterValidator(_with_error)]
SearchWidths = Annotated[list[Annotated[str, _one_of("width model", SEARCH_WIDTHS),
                                   AfterValidator(Width)]],
                         _distinct("widths", SEARCH_WIDTHS)]


class _Frozen(BaseModel):
    # strict: a config saying size: "256" or seed: true is a slip, not something to coerce.
    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)


# ---------------------------------------------------------------- the models

class MotionConfig(_Frozen):
    """Camera paths the final shader is also rendered along, for flicker (docs/evaluation.md)."""

    paths: Annotated[list[Annotated[str, _one_of("camera path", CAMERA_PATHS)]],
                     _distinct("paths", CAMERA_PATHS)] = ["dolly", "rotate", "pan"]
    frames: Annotated[int, Field(ge=2, le=240)] = 12
    size: Annotated[int, Field(ge=16, le=1024)] = 128
    spp_truth: Annotated[int, Field(ge=MIN_SPP_TRUTH, le=MAX_SPP_TRUTH)] = 1024


class SourceConfig(_Frozen):
    """How the shader's source is read (docs/conventions.md): its convention (detected when
    left out), the out parameter that is a function entry's colour, preprocessor macros and
    include directories, uniform values, and the canvas of pixel-coordinate shaders."""

    convention: Annotated[str, _one_of("convention", CONVENTIONS)] | None = None
    output: GLSLName | None = None
    defines: dict[GLSLName, Annotated[Any, AfterValidator(_macro_value)]] = {}
    include: Annotated[list[Directory], Field(max_length=64)] = []
    uniforms: Annotated[dict[GLSLName, UniformValue], Field(max_length=256)] = {}
    canvas: Annotated[list[Annotated[int, Field(ge=1, le=MAX_CANVAS)]],
                      Field(min_length=2, max_length=2)] = list(DEFAULT_CANVAS)
    canvas_span: Annotated[float, Field(ge=1e-3, le=1e4, allow_inf_nan=False)] = \
        DEFAULT_CANVAS_SPAN


class SceneConfig(_Frozen):
    size: Annotated[int, Field(ge=16, le=4096)] = 256
    train_views: Annotated[str, _one_of("view set", VIEW_SETS)] = "paper"
    heldout_views: Annotated[str, _one_of("view set", VIEW_SETS)] = "heldout"
    sigma_px: Annotated[float, Field(ge=MIN_SIGMA_PX, le=MAX_SIGMA_PX,
                                     allow_inf_nan=False)] = 0.5
    footprint: Annotated[str, _one_of("footprint convention", FOOTPRINT_CONVENTIONS)] = "diagonal"
    # the surface under every view (docs/geometry.md): the plane, or a quadric filling the frame
    geometry: Annotated[str, _one_of("geometry", GEOMETRIES)] = "plane"
    texture_scale: Positive | None = None  # overrides every view's camera texture_scale
    # band-limited renders blend with the sky by the plane's analytic pixel coverage
    horizon_coverage: bool = True
    # off by default: the frames' ground truth costs about as much as the training views'
    motion: MotionConfig | None = None


class ProtocolConfig(_Frozen):
    spp_truth: Annotated[int, Field(ge=MIN_SPP_TRUTH, le=MAX_SPP_TRUTH)] = 2048
    # (one sample is the 1spp method)
    spp_baseline: Annotated[int, Field(ge=2, le=MAX_SPP_BASELINE)] = 16
    # stratified: fixed offsets rotated per pixel; random: the paper's independent samples
    baseline: Annotated[str, _one_of("baseline", BASELINES)] = "stratified"


class SearchConfig(_Frozen):
    preset: Annotated[str, _one_of("preset", PRESETS)] = "quick"
    seed: Annotated[int, Field(ge=0)] = 0
    kernel: Annotated[str, _one_of("kernel", KERNELS), AfterValidator(Filter)] = DEFAULT_KERNEL
    objectives: Objectives = ["error"]
    # the width models the search may give each replaced node (a gene per node picks one;
    # Nelder-Mead fits dataflow's affine terms or the others' scale: docs/moments.md)
    widths: SearchWidths = list(DEFAULT_SEARCH)
    # with several widths: a model per replaced node, or one for the whole shader
    width_choice: Annotated[str, _one_of("width choice", MODEL_CHOICES)] = DEFAULT_MODEL_CHOICE

    @model_validator(mode="after")
    def _choice_fits_the_widths(self) -> SearchConfig:
        try:
            check_choice(self.widths, self.width_choice)
        except ValueError as exc:
            raise _Nested(("width_choice",), str(exc)) from None
        return self


class OutputConfig(_Frozen):
    images: bool = True
    export_glsl: bool = True
    report: bool = True


class ExperimentConfig(_Frozen):
    name: Name | None = None  # default: the shader's stem
    shader: File
    entry: GLSLName | None = None  # detected with the convention when left out
    source: SourceConfig = Field(default_factory=SourceConfig)
    scene: SceneConfig = Field(default_factory=SceneConfig)
    protocol: ProtocolConfig = Field(default_factory=ProtocolConfig)
    search: SearchConfig = Field(default_factory=SearchConfig)
    output: OutputConfig = Field(default_factory=OutputConfig)

    @model_validator(mode="before")
    @classmethod
    def _default_name(cls, data: Any) -> Any:
        shader = data.get("shader") if isinstance(data, dict) else None
        if isinstance(shader, (str, Path)) and Path(shader).stem and data.get("name") is None:
            data = {**data, "name": Path(shader).stem}
        return data


class SweepConfig(_Frozen):
    name: Name
    experiments: list[File] = []
    base: dict[str, Any] = {}  # experiment fields laid over each experiment file
    grid: dict[str, list] = {}  # dotted experiment key -> the values it takes
    workers: Annotated[int, Field(ge=1, le=MAX_WORKERS)] = 2

    @field_validator("base")
    @classmethod
    def _check_base(cls, base: dict, info: ValidationInfo) -> dict:
        return _check_partial(ExperimentConfig, base, (), info.context)

    @field_validator("grid")
    @classmethod
    def _check_grid(cls, grid: dict, info: ValidationInfo) -> dict:
        out = {}
        for key, values in grid.items():
            if key not in _LEAVES:
                raise _Nested((key,), f"unknown grid key {key!r}; valid keys: {', '.join(_LEAVES)}",
                              at_key=True)
            if not values:
                raise _Nested((key,), "a grid key needs at least one value")
            out[key] = [_check_leaf(key, v, (key, i), info.context) for i, v in enumerate(values)]
        return out

    @model_validator(mode="after")
    def _has_shader(self) -> SweepConfig:
        if not self.experiments and "shader" not in self.base and "shader" not in self.grid:
            raise _Nested(("experiments",), "no experiment files, and neither base nor grid "
                          "gives a shader")
        return self

    @model_validator(mode="after")
    def _not_absurd(self) -> SweepConfig:
        count = job_count(self)
        if count > MAX_JOBS:
            factors = [f"{len(self.experiments)} experiment files"] if self.experiments else []
            factors += [f"{len(values)} {key}" for key, values in self.grid.items()]
            raise _Nested(("grid",) if self.grid else ("experiments",),
                          f"the sweep has {count} jobs ({' x '.join(factors)}); at most "
                          f"{MAX_JOBS} are allowed: split it into smaller sweeps", at_key=True)
        return self


def job_count(sweep: SweepConfig) -> int:
    """How many jobs :func:`expand` gives, without expanding."""
    return max(1, len(sweep.experiments)) * math.prod(len(v) for v in sweep.grid.values())


def _submodel(field) -> type[BaseModel] | None:
    ann = field.annotation
    return ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None


def _leaf_adapters(model: type[BaseModel], prefix: str = ""):
    for name, field in model.model_fields.items():
        sub = _submodel(field)
        if sub is not None:
            yield from _leaf_adapters(sub, f"{prefix}{name}.")
        else:
            kind: Any = (Annotated[(field.annotation, *field.metadata)] if field.metadata
                         else field.annotation)
            yield prefix + name, TypeAdapter(kind, config=ConfigDict(strict=True))


# Every dotted experiment key a grid may vary, each with its field's own validation.
_LEAVES: dict[str, TypeAdapter] = dict(_leaf_adapters(ExperimentConfig))


def _check_leaf(dotted: str, value: Any, where: tuple, context) -> Any:
    try:
        return _LEAVES[dotted].validate_python(value, context=context)
    except ValidationError as e:
        err = e.errors(include_url=False)[0]
        sub, message = _explain(err, None)
        raise _Nested(where + tuple(err["loc"]) + sub, message) from None


def _check_partial(model: type[BaseModel], data: dict, where: tuple, context) -> dict:
    """Check a subset of ``model``'s fields (a sweep's base), key by key."""
    out = {}
    for key, value in data.items():
        field = model.model_fields.get(key)
        if field is None:
            raise _Nested(where + (key,), f"unknown key {key!r}; valid keys: "
                          f"{', '.join(model.model_fields)}", at_key=True)
        sub = _submodel(field)
        if sub is None:
            out[key] = _check_leaf(".".join(where + (key,)), value, where + (key,), context)
        elif isinstance(value, dict):
            out[key] = _check_partial(sub, value, where + (key,), context)
        else:
            raise _Nested(where + (key,), f"expected a mapping with keys: "
                          f"{', '.join(sub.model_fields)}; got {value!r}")
    return out


def _fields_at(model: type[BaseModel] | None, loc: tuple) -> list[str] | None:
    for part in loc:
        field = model.model_fields.get(part) if model and isinstance(part, str) else None
        model = _submodel(field) if field else None
    return list(model.model_fields) if model else None


def _explain(err: Mapping[str, Any], model: type[BaseModel] | None) -> tuple[tuple, str]:
    """(extra location inside the value, message) for one pydantic error."""
    kind, loc, value = err["type"], tuple(err["loc"]), err.get("input")
    if kind == "value_error":
        cause = err["ctx"]["error"]
        return (cause.subpath, cause.message) if isinstance(cause, _Nested) else ((), str(cause))
    if kind == "extra_forbidden":
        valid = _fields_at(model, loc[:-1])
        return (), f"unknown key {loc[-1]!r}" + (f"; valid keys: {', '.join(valid)}" if valid else "")
    if kind == "missing":
        return (), "required key is missing"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        valid = _fields_at(model, loc)
        return (), (f"expected a mapping with keys: {', '.join(valid)}" if valid
                    else "expected a mapping") + f"; got {value!r}"
    if kind == "path_type":
        return (), f"expected a file path; got {value!r}"
    msg = err["msg"]
    return (), f"{msg[0].lower()}{msg[1:]}; got {value!r}"


def source_options(config: ExperimentConfig) -> SourceOptions:
    """How ``config``'s shader is read, as clbl.shader.load takes it."""
    src = config.source
    uniforms = {k: tuple(v) if isinstance(v, list) else (v,) for k, v in src.uniforms.items()}
    return SourceOptions(src.convention, config.entry, src.output, uniforms,
                         (src.canvas[0], src.canvas[1]), dict(src.defines), tuple(src.include),
                         src.canvas_span)
