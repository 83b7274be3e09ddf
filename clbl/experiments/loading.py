"""Config files read with positions: YAML composed into nodes so that each key and item keeps
its line and column, and every failure (bad YAML, a schema error from
:mod:`clbl.experiments.schema`) reported as a :class:`ConfigError` at ``FILE:LINE: KEY``."""

from __future__ import annotations

import re

from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from clbl.experiments.schema import (ConfigError, ExperimentConfig, SweepConfig, _explain,
                                     _Nested)

_Model = TypeVar("_Model", bound=BaseModel)  # the config model a source is validated as

# ---------------------------------------------------------------- YAML with positions

# Values a config may expand to through aliases and merge keys: real configs have hundreds;
# a "billion laughs" file of ten lines has 10^9, and walking it would never end.
MAX_VALUES = 100_000
_MERGE = "tag:yaml.org,2002:merge"
MAX_CONFIG_BYTES = 1 << 20  # a 6 MB YAML list took over 100 s to load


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
        if len(self._sizes) > MAX_VALUES:  # (every node counted once: the file's own values)
            raise _Nested(path, f"this holds more than {MAX_VALUES} values, more than an "
                          "experiment or a sweep needs", at_key=True)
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


# YAML 1.2 floats without a dot (5e-1, 1E+3): YAML 1.1, which PyYAML reads, makes them strings
_LineLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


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
            with open(path, "rb") as f:  # (never more than the cap: /dev/zero is endless)
                data = f.read(MAX_CONFIG_BYTES + 1)
            if len(data) > MAX_CONFIG_BYTES:
                raise ConfigError(path, "", None, f"cannot read config: it is over "
                                  f"{MAX_CONFIG_BYTES // 1024} KiB (an experiment or sweep "
                                  "takes a few dozen lines)")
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

    def validate(self, model: type[_Model], context: dict) -> _Model:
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
