"""Shader source files: read bounded, decoded as UTF-8, line ends normalized.

Every position clbl reports is a line and column of a :class:`SourceFile`'s text, which is
the file as written with CR LF and lone CR line ends made LF (GLSL ends a line at either) and a
byte-order mark removed.
"""

from __future__ import annotations

import bisect
import contextlib
import functools
import sys
import types
from dataclasses import dataclass
from pathlib import Path

from clbl.source.errors import ShaderError, ShaderSyntaxError, Span, UnsupportedError

# The front end takes about 1 s per 100 KiB of statements (and the OpenCL compiler more):
# a larger file is not a shader someone wrote, and would cost minutes and gigabytes.
MAX_SOURCE_BYTES = 256 << 10


def normalize(text: str) -> str:
    """Line ends as LF, no byte-order mark."""
    return text.replace("\r\n", "\n").replace("\r", "\n").removeprefix("\ufeff")


@dataclass(frozen=True)
class SourceFile:
    """One file of a shader's source: ``name`` as messages show it, ``text`` normalized."""

    name: str
    text: str

    @functools.cached_property
    def line_starts(self) -> tuple[int, ...]:
        return (0,) + tuple(i + 1 for i, c in enumerate(self.text) if c == "\n")

    def position(self, offset: int) -> tuple[int, int]:
        """1-based (line, column) of a character offset."""
        line = bisect.bisect_right(self.line_starts, offset)
        return line, offset - self.line_starts[line - 1] + 1

    def line_text(self, line: int) -> str:
        if not 0 < line <= len(self.line_starts):
            return ""
        start = self.line_starts[line - 1]
        end = self.text.find("\n", start)
        return self.text[start:] if end < 0 else self.text[start:end]

    def span(self, line: int, column: int, end_line: int | None = None,
             end_column: int | None = None, macro: str = "") -> Span:
        return Span(self.name, line, column, line if end_line is None else end_line,
                    column + 1 if end_column is None else end_column, self.text, macro)


def too_large(filename: str, size: int | None = None) -> UnsupportedError:
    """The file is too large to be a shader (``size`` in bytes, where known)."""
    known = f" ({size / 1024:.0f} KiB)" if size else ""
    return UnsupportedError(f"the shader is larger than {MAX_SOURCE_BYTES >> 10} KiB{known}, "
                            "the most clbl reads", filename=filename)


#: Python frames the front end may use below its caller, whatever the caller's own depth (the
#: CLI's click frames made a 161-deep expression fail there that passed in-process)
STACK_BUDGET = 900


@contextlib.contextmanager
def stack_budget(frames: int = STACK_BUDGET):
    """Run with the recursion limit ``frames`` above the current depth: what nests too deeply
    for clbl is the same from every caller."""
    depth = 0
    frame: types.FrameType | None = sys._getframe()
    while frame is not None:
        depth, frame = depth + 1, frame.f_back
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(depth + frames)
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


_OPEN, _CLOSE = "([{", ")]}"
_CHAIN = set("+-*/%?:&|^<>")


def too_deep(filename: str, source: str) -> UnsupportedError:
    """The shader nests deeper than clbl's recursive passes follow, located at the deepest
    bracket or at the statement with the longest chain of operators, whichever is deeper."""
    depth, best, at = 0, 0, 0
    chain, longest, chain_at = 0, 0, 0
    for i, c in enumerate(source):  # (comments and strings are rare and do no harm here)
        if c in _OPEN:
            depth += 1
            if depth > best:
                best, at = depth, i
        elif c in _CLOSE:
            depth = max(depth - 1, 0)
        elif c in ";{}":
            chain = 0
        if c in _CHAIN:
            chain += 1
            if chain > longest:
                longest, chain_at = chain, i
    what, where = ((f"{best} levels of brackets", at) if best >= longest // 2 else
                   (f"a chain of {longest} operators", chain_at))
    text = SourceFile(filename, source)
    line, column = text.position(where)
    return UnsupportedError(f"the shader nests too deeply for clbl here ({what}): split the "
                            "expression into statements", text.span(line, column))


def from_text(text: str, name: str = "<string>") -> SourceFile:
    if len(text) > MAX_SOURCE_BYTES:
        raise too_large(name, len(text.encode("utf-8", "replace")))
    return SourceFile(name, normalize(text))


def read_source(path: str | Path, name: str | None = None) -> SourceFile:
    """The file at ``path``, read at most MAX_SOURCE_BYTES (the path may be /dev/zero)."""
    path = Path(path)
    name = str(path) if name is None else name
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SOURCE_BYTES + 1)
            if len(data) > MAX_SOURCE_BYTES:
                size = path.stat().st_size  # 0 for a device or a pipe: unknown
                raise too_large(name, size)
    except OSError as exc:
        raise ShaderError(f"cannot read shader: {exc.strerror or exc}", filename=name) from None
    return SourceFile(name, normalize(decode(data, name)))


def decode(data: bytes, filename: str) -> str:
    """UTF-8 source text; an invalid byte is a syntax error at its line and column."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        text = normalize(data.decode("utf-8", "replace"))
        before = normalize(data[:exc.start].decode("utf-8", "replace"))
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        span = Span(filename, line, column, line, column + 1, text)
        raise ShaderSyntaxError(f"invalid UTF-8 byte 0x{data[exc.start]:02x}: shaders are "
                                "UTF-8 text", span) from None
