"""Experiment and sweep configs: YAML files validated by pydantic models.

Names (kernel, preset, view set, footprint convention, objective) are checked against
the registries the code uses.  Every failure is a :class:`ConfigError` at the file,
dotted key and line: the YAML is composed into nodes so each key and item keeps its
position, and pydantic's error locations are mapped back onto them.  A sweep is
experiment files (or none) x a ``base`` laid over each x the product of a ``grid`` of
dotted keys; :func:`expand` gives JSON-able job dicts for :func:`experiment_from_dict`.
"""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import (AfterValidator, BaseModel, ConfigDict, Field, Strict, TypeAdapter,
                      ValidationError, ValidationInfo, field_validator, model_validator)

from clbl.bandlimit.primitives import KERNELS
from clbl.ga.presets import PRESETS
from clbl.protocol import BASELINES
from clbl.scene import FOOTPRINT_CONVENTIONS, VIEW_SETS
from clbl.scene.paths import PATHS as CAMERA_PATHS

# The search's objectives; clbl.ga.search reads them as a tuple of these names.
OBJECTIVES = ("error", "cost")
from clbl.bandlimit.widths import SEARCHABLE as SEARCH_WIDTHS  # noqa: E402  (the search's)
# Jobs a sweep may have: each takes minutes, so more is a slip in the grid, and its
# planning alone (validated configs, statuses) would take minutes and gigabytes.
MAX_JOBS = 10_000

__all__ = ["ConfigError", "ExperimentConfig", "OBJECTIVES", "OutputConfig", "ProtocolConfig",
           "SceneConfig", "SearchConfig", "SweepConfig", "expand", "experiment_from_dict",
           "job_count", "load_config", "load_experiment", "load_sweep", "MAX_JOBS"]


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


def _existing_file(value: Path, info: ValidationInfo) -> Path:
    """Resolve against the config file's directory first, then the current directory."""
    value = value.expanduser()
    base = (info.context or {}).get("base_dir")
    dirs = [Path(d).resolve() for d in (base, Path.cwd()) if d and not value.is_absolute()]
    for candidate in [d / value for d in dirs] or [value]:
        if candidate.is_file():
            return candidate.resolve()
    looked = f" (looked in {', '.join(dict.fromkeys(map(str, dirs)))})" if dirs else ""
    raise ValueError(f"file not found: '{value}'{looked}")


def _inside(name: str) -> str:
    """A name that becomes a directory under the output directory must stay inside it."""
    if "\0" in name or Path(name).is_absolute() or ".." in Path(name).parts:
        raise ValueError(f"name must be a relative name without '..' (it names a directory "
                         f"under the output directory); got {name!r}")
    return name


def _identifier(name: str) -> str:
    if not name.isidentifier():
        raise ValueError(f"entry must be a function name; got {name!r}")
    return name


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
Name = Annotated[str, Field(min_length=1), AfterValidator(_inside)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]  # .inf passes gt=0
Objectives = Annotated[list[Annotated[str, _one_of("objective", OBJECTIVES)]],
                       AfterValidator(_with_error)]
SearchWidths = Annotated[list[Annotated[str, _one_of("width model", SEARCH_WIDTHS)]],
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
    spp_truth: Annotated[int, Field(ge=16)] = 1024


class SceneConfig(_Frozen):
    size: Annotated[int, Field(ge=16, le=4096)] = 256
    train_views: Annotated[str, _one_of("view set", VIEW_SETS)] = "paper"
    heldout_views: Annotated[str, _one_of("view set", VIEW_SETS)] = "heldout"
    sigma_px: Positive = 0.5
    footprint: Annotated[str, _one_of("footprint convention", FOOTPRINT_CONVENTIONS)] = "diagonal"
    texture_scale: Positive | None = None  # overrides every view's camera texture_scale
    # band-limited renders blend with the sky by the plane's analytic pixel coverage
    horizon_coverage: bool = True
    # off by default: the frames' ground truth costs about as much as the training views'
    motion: MotionConfig | None = None


class ProtocolConfig(_Frozen):
    spp_truth: Annotated[int, Field(ge=16)] = 2048
    spp_baseline: Annotated[int, Field(ge=2)] = 16  # one sample is the 1spp method
    # stratified: fixed offsets rotated per pixel; random: the paper's independent samples
    baseline: Annotated[str, _one_of("baseline", BASELINES)] = "stratified"


class SearchConfig(_Frozen):
    preset: Annotated[str, _one_of("preset", PRESETS)] = "quick"
    seed: Annotated[int, Field(ge=0)] = 0
    kernel: Annotated[str, _one_of("kernel", KERNELS)] = "tent"
    objectives: Objectives = ["error"]
    # the width models the search may give each replaced node (a gene per node picks one;
    # Nelder-Mead fits dataflow's affine terms or the others' scale: docs/moments.md)
    widths: SearchWidths = ["dataflow"]


class OutputConfig(_Frozen):
    images: bool = True
    export_glsl: bool = True
    report: bool = True


class ExperimentConfig(_Frozen):
    name: Name | None = None  # default: the shader's stem
    shader: File
    entry: Annotated[str, AfterValidator(_identifier)] = "shade"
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
    workers: Annotated[int, Field(ge=1)] = 2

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
            kind = Annotated[(field.annotation, *field.metadata)] if field.metadata else field.annotation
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


# ---------------------------------------------------------------- YAML with positions

# Values a config may expand to through aliases and merge keys: real configs have hundreds;
# a "billion laughs" file of ten lines has 10^9, and walking it would never end.
MAX_VALUES = 100_000
_MERGE = "tag:yaml.org,2002:merge"


class _LineLoader(yaml.SafeLoader):
    """A SafeLoader that builds plain data from composed nodes and remembers where
    each mapping key and sequence item starts: ``positions`` maps a key path to
    (line, key column, value column), the line 1-based and the columns 0-based.

    An alias is walked again wherever it is used (so each use gets its positions); the
    size of the whole walk is counted first, once per node, and refused past MAX_VALUES."""

    def load_located(self):
        self.positions: dict[tuple, tuple[int, int, int]] = {}
        self._sizes: dict[int, int] = {}
        self._pairs_of: dict[int, list] = {}
        node = self.get_single_node()
        if node is None:
            return None
        self._place((), node)
        if self._size(node, set()) > MAX_VALUES:
            self._refuse_bomb(node, ())
        return self._build(node, (), node)

    def _pairs(self, node) -> list[tuple[Any, Any, bool]]:
        """A mapping's (key node, value node, own) pairs, merge keys (<<) flattened the way
        SafeLoader does, merged pairs first; the nodes are never changed, as an anchored
        mapping is met again at every alias of it."""
        if id(node) in self._pairs_of:
            return self._pairs_of[id(node)]
        merged, own = [], []
        for knode, vnode in node.value:
            if knode.tag != _MERGE:
                own.append((knode, vnode, True))
                continue
            sources = vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode]
            for source in reversed(sources):  # earlier mappings in a list win
                if not isinstance(source, yaml.MappingNode):
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"expected a mapping for merging, but found {source.id}",
                        source.start_mark)
                merged += [(k, v, False) for k, v, _ in self._pairs(source)]
        self._pairs_of[id(node)] = merged + own
        return merged + own

    def _size(self, node, active: set[int]) -> int:
        """How many values building ``node`` visits, aliases walked again; each node's size
        is computed once, so a bomb costs its own length, not its expansion."""
        if id(node) in self._sizes:
            return self._sizes[id(node)]
        if id(node) in active:
            raise _Recursive(node)
        active.add(id(node))
        size = 1
        if isinstance(node, yaml.SequenceNode):
            size += sum(self._size(item, active) for item in node.value)
        elif isinstance(node, yaml.MappingNode):
            for knode, vnode in node.value:
                if knode.tag != _MERGE:
                    size += self._size(knode, active) + self._size(vnode, active)
                else:  # a merge adds the pairs of the mappings it names
                    sources = vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode]
                    size += sum(self._size(s, active) - 1 for s in sources)
        active.discard(id(node))
        self._sizes[id(node)] = size
        return size

    def _refuse_bomb(self, node, path: tuple):
        """Fail at the deepest key whose value alone is too large."""
        while isinstance(node, yaml.MappingNode):
            big = next(((k, v) for k, v in node.value
                        if k.tag != _MERGE and self._sizes[id(v)] > MAX_VALUES), None)
            if big is None or not isinstance(big[0], yaml.ScalarNode):
                break
            path, node = path + (str(big[0].value),), big[1]
            self._place(path, big[0])
        raise _Nested(path, f"YAML aliases here expand to more than {MAX_VALUES} values "
                      "(an alias bomb?); write the values out", at_key=True)

    def _build(self, node, path: tuple, key_node):
        k, v = key_node.start_mark, node.start_mark
        self.positions[path] = (k.line + 1, k.column, v.column if v.line == k.line else k.column)
        if isinstance(node, yaml.SequenceNode):
            return [self._build(item, path + (i,), item) for i, item in enumerate(node.value)]
        if not isinstance(node, yaml.MappingNode):
            return self.construct_object(node, deep=True)
        out: dict[str, Any] = {}
        merged: set[str] = set()  # keys so far only from a merge, which own keys may override
        for knode, vnode, own in self._pairs(node):
            key = self.construct_object(knode, deep=True)
            here = path + (str(key),)
            if not isinstance(key, str):
                self._fail(here, knode, f"keys must be strings; got {key!r} (quote it)")
            if key in out and key not in merged:
                self._fail(here, knode, f"duplicate key {key!r} "
                           f"(first at line {self.positions[here][0]})")
            (merged.discard if own else merged.add)(key)
            out[key] = self._build(vnode, here, knode)
        return out

    def _place(self, path: tuple, key_node) -> None:
        mark = key_node.start_mark
        self.positions[path] = (mark.line + 1, mark.column, mark.column)

    def _fail(self, path: tuple, key_node, message: str):
        self._place(path, key_node)
        raise _Nested(path, message, at_key=True)


class _Recursive(Exception):
    """An anchor whose value contains an alias of itself: its data would be infinite."""

    def __init__(self, node):
        super().__init__("recursive alias")
        self.node = node


def _dotted(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + str(part)
    return out


class _Source:
    """One config file: its text, its data and where each key sits."""

    def __init__(self, path, text: str = ""):
        self.path, self.lines = path, text.splitlines()
        self.positions: dict[tuple, tuple[int, int, int]] = {}
        self.data: Any = None

    @classmethod
    def read(cls, path) -> _Source:
        path = Path(path)
        try:
            data = path.read_bytes()
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            line = data.count(b"\n", 0, e.start) + 1
            raise ConfigError(path, "", line, f"cannot read config: invalid UTF-8 byte "
                              f"0x{data[e.start]:02x} (configs are UTF-8 text)") from None
        except OSError as e:
            raise ConfigError(path, "", None, f"cannot read config: {e.strerror or e}") from None
        src = cls(path, text)
        try:
            loader = _LineLoader(text)
        except yaml.reader.ReaderError as e:  # a control character, refused before parsing
            line = text.count("\n", 0, e.position) + 1
            raise ConfigError(path, "", line, f"invalid YAML: character {chr(e.character)!r} "
                              "is not allowed") from None
        try:
            src.data = loader.load_located()
            src.positions = loader.positions
        except _Nested as e:
            src.positions = loader.positions
            raise src.error(e.subpath, e.message) from None
        except yaml.MarkedYAMLError as e:
            mark, message = e.problem_mark or e.context_mark, f"invalid YAML: {e.problem or e.context}"
            if e.context and e.context_mark and e.problem:
                message += f" ({e.context} at line {e.context_mark.line + 1})"
            src.positions = {(): (mark.line + 1, mark.column, mark.column)} if mark else {}
            raise src.error((), message) from None
        except _Recursive as e:
            mark = e.node.start_mark
            src.positions = {(): (mark.line + 1, mark.column, mark.column)}
            raise src.error((), "invalid YAML: this anchor's value contains an alias of "
                            "itself (its data would be infinite)") from None
        except RecursionError:
            mark = loader.get_mark()
            src.positions = {(): (mark.line + 1, mark.column, mark.column)}
            raise src.error((), "invalid YAML: nested too deeply") from None
        except yaml.YAMLError as e:
            raise ConfigError(path, "", None, f"invalid YAML: {e}") from None
        finally:
            loader.dispose()
        return src

    def _line(self, line: int | None) -> str | None:
        return self.lines[line - 1] if line and 0 < line <= len(self.lines) else None

    def error(self, loc, message: str, on_value: bool = False) -> ConfigError:
        """A ConfigError at ``loc``, placed at the nearest key of it that has a position."""
        loc = tuple(loc)
        n = next((n for n in range(len(loc), -1, -1) if loc[:n] in self.positions), None)
        if n is None:
            return ConfigError(self.path, _dotted(loc), None, message)
        line, key_column, value_column = self.positions[loc[:n]]
        column = value_column if on_value and n == len(loc) else key_column
        return ConfigError(self.path, _dotted(loc), line, message, column=column,
                           source=self._line(line))

    def validate(self, model: type[BaseModel], context: dict) -> BaseModel:
        keys = ", ".join(model.model_fields)
        if self.data is None:
            raise ConfigError(self.path, "", 1 if isinstance(self.path, Path) else None,
                              f"empty config; expected a mapping with keys: {keys}")
        if not isinstance(self.data, dict):
            raise self.error((), f"the top level must be a mapping with keys: {keys}; "
                             f"got a {type(self.data).__name__}")
        try:
            return model.model_validate(self.data, context=context)
        except ValidationError as e:
            raise self.from_validation(e, model) from None

    def from_validation(self, exc: ValidationError, model: type[BaseModel]) -> ConfigError:
        """The first of pydantic's errors in file order, at its key's line."""
        found = []
        for i, err in enumerate(exc.errors(include_url=False)):
            sub, message = _explain(err, model)
            cause = err.get("ctx", {}).get("error")
            at_key = err["type"] in ("extra_forbidden", "missing") or getattr(cause, "at_key", False)
            e = self.error(tuple(err["loc"]) + sub, message, on_value=not at_key)
            found.append((e.line or 0, i, e))
        return min(found)[2]


def _fields_at(model: type[BaseModel] | None, loc: tuple) -> list[str] | None:
    for part in loc:
        field = model.model_fields.get(part) if model and isinstance(part, str) else None
        model = _submodel(field) if field else None
    return list(model.model_fields) if model else None


def _explain(err: dict, model: type[BaseModel] | None) -> tuple[tuple, str]:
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


# ---------------------------------------------------------------- public API

def load_experiment(path) -> ExperimentConfig:
    """Read and validate one experiment YAML file."""
    return _Source.read(path).validate(ExperimentConfig, {"base_dir": Path(path).parent})


def load_sweep(path) -> SweepConfig:
    """Read and validate a sweep YAML file and every experiment file it lists."""
    return _sweep(_Source.read(path), path)


def _sweep(src: _Source, path) -> SweepConfig:
    sweep = src.validate(SweepConfig, {"base_dir": Path(path).parent})
    for experiment in sweep.experiments:
        load_experiment(experiment)  # its errors point into that file
    return sweep


def load_config(path) -> ExperimentConfig | SweepConfig:
    """An experiment or a sweep file, told apart by the sweep's own keys."""
    src = _Source.read(path)
    if isinstance(src.data, dict) and {"experiments", "grid", "base"} & set(src.data):
        return _sweep(src, path)
    return src.validate(ExperimentConfig, {"base_dir": Path(path).parent})


def experiment_from_dict(data: Any, origin_path=None) -> ExperimentConfig:
    """Validate a plain dict (a job from :func:`expand`); relative paths resolve
    against ``origin_path``'s directory when given."""
    src = _Source(origin_path or "<dict>")
    src.data = data
    return src.validate(ExperimentConfig, {"base_dir": Path(origin_path).parent} if origin_path else {})


def _merge(under: dict, over: dict) -> dict:
    out = dict(under)
    for key, value in over.items():
        both = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = _merge(out[key], value) if both else value
    return out


def _text(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return "+".join(_text(v) for v in value)
    return str(value).lower() if isinstance(value, bool) or value is None else str(value)


_UNSAFE = re.compile(r"[^A-Za-z0-9._+=-]+")


def _job_id(config: ExperimentConfig, keys: list[str], combo: tuple) -> str:
    shorts = [k.rsplit(".", 1)[-1] for k in keys]
    parts = [config.name]
    for key, short, value in zip(keys, shorts, combo):
        if key == "name" or (key == "shader" and config.name == config.shader.stem):
            continue  # already in the name
        label = short if shorts.count(short) == 1 else key
        parts.append(f"{label}={Path(value).stem if key == 'shader' else _text(value)}")
    return _UNSAFE.sub("-", "__".join(parts)).lstrip(".-") or "job"


def expand(sweep: SweepConfig) -> list[tuple[str, dict]]:
    """The sweep's jobs, as (job_id, JSON-able experiment dict) in a fixed order:
    experiment files in order, then the grid's product with keys sorted (shader first)."""
    sources = []
    for path in sweep.experiments:
        src = _Source.read(path)
        config = src.validate(ExperimentConfig, {"base_dir": Path(path).parent})
        sources.append({**src.data, "shader": str(config.shader)})
    keys = sorted(sweep.grid, key=lambda k: (k != "shader", k))
    jobs, seen = [], set()
    for source in sources or [{}]:
        for combo in itertools.product(*(sweep.grid[k] for k in keys)):
            data = _merge(source, sweep.base)
            for key, value in zip(keys, combo):
                for part in reversed(key.split(".")):
                    value = {part: value}
                data = _merge(data, value)
            config = experiment_from_dict(data)
            job_id, n = _job_id(config, keys, combo), 1
            while job_id in seen:  # two files naming one shader, say
                n += 1
                job_id = f"{_job_id(config, keys, combo)}__{n}"
            seen.add(job_id)
            jobs.append((job_id, config.model_dump(mode="json")))
    return jobs

