"""Shader source files: read bounded, decoded as UTF-8, line ends normalized.

Every position clbl reports is a line and column of a :class:`SourceFile`'s text, which is
the file as written with CR LF and lone CR line ends made LF (GLSL ends a line at either) and a
byte-order mark removed.
"""

from __future__ import annotations

import bisect
import functools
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


def too_deep(filename: str, source: str) -> UnsupportedError:
    return UnsupportedError("the shader is nested too deeply for clbl",
                            Span(filename, 1, 1, 1, 2, source))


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
