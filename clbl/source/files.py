"""Shader source files: read bounded, decoded as UTF-8, line ends normalized.

Every position clbl reports is a line and column of a :class:`SourceFile`'s text, which is
the file as written with CR LF and lone CR line ends made LF (GLSL ends a line at either) and a
byte-order mark removed.
"""

from __future__ import annotations

import bisect
import contextvars
import functools
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

from clbl.source.errors import ShaderError, ShaderSyntaxError, Span, UnsupportedError

# The front end takes about 1 s per 100 KiB of statements (and the OpenCL compiler more):
# a larger file is not a shader someone wrote, and would cost minutes and gigabytes.
MAX_SOURCE_BYTES = 256 << 10

P = ParamSpec("P")
R = TypeVar("R")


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


#: The deepest a shader's syntax may nest, counted on its parse tree: calls in calls, or
#: the operators of one chain (a sum of 5,000 terms, a ladder of 600 ``?:``), the branches of
#: an ``else if`` ladder.  Deeper is refused, located at the deepest point.
MAX_SYNTAX_DEPTH = 12000

#: Python frames a recursive pass of clbl may use per level of syntax (the parser's tree
#: builder, the type checker and the elaborator each take a few), and the stack of the thread
#: those passes, and the OpenCL compiler, run on: within MAX_SYNTAX_DEPTH neither runs out,
#: whoever the caller and however deep its own stack (PoCL's LLVM overflowed the main
#: thread's 8 MiB on a chain of 2,000 dependent selects).
FRAMES_PER_LEVEL = 12
DEEP_STACK_BYTES = 1 << 30

_on_deep_stack = threading.local()
_DEEP_LIMIT = FRAMES_PER_LEVEL * MAX_SYNTAX_DEPTH + 1000


class _RaisedLimit:
    """The recursion limit raised to _DEEP_LIMIT while any deep call runs, and restored after
    the last: the limit is the interpreter's, not a thread's."""

    def __init__(self) -> None:
        self.lock, self.running, self.saved = threading.Lock(), 0, 0

    def enter(self) -> None:  # (under self.lock)
        self.running += 1
        if self.running == 1:
            self.saved = sys.getrecursionlimit()
            sys.setrecursionlimit(max(self.saved, _DEEP_LIMIT))

    def leave(self) -> None:
        with self.lock:
            self.running -= 1
            if self.running == 0:
                sys.setrecursionlimit(self.saved)


_raised = _RaisedLimit()


def on_deep_stack(fn: Callable[..., R], *args: Any, **kwargs: Any) -> R:
    """``fn(*args, **kwargs)`` on a thread with DEEP_STACK_BYTES of stack and a recursion limit
    of FRAMES_PER_LEVEL per level of MAX_SYNTAX_DEPTH (directly where already on one).  The
    caller waits for it where Ctrl-C can reach it (the thread, a daemon, is left to end on its
    own: the CLI then exits without native destructors, clbl.cli.entry); the context variables
    go along."""
    if getattr(_on_deep_stack, "active", False):
        return fn(*args, **kwargs)
    outcome: dict[str, Any] = {}
    context = contextvars.copy_context()

    def run() -> None:
        _on_deep_stack.active = True
        try:
            outcome["value"] = context.run(fn, *args, **kwargs)
        except BaseException as exc:  # (raised again on the caller's thread)
            outcome["error"] = exc

    with _raised.lock:
        size = threading.stack_size(DEEP_STACK_BYTES)
        try:
            thread = threading.Thread(target=run, name="clbl-deep-stack", daemon=True)
            _raised.enter()
            thread.start()
        except RuntimeError:  # (no address space for such a stack: run on this one)
            thread = None
        finally:
            threading.stack_size(size)
    try:
        if thread is None:
            return fn(*args, **kwargs)
        thread.join()  # (a KeyboardInterrupt lands here)
    finally:
        _raised.leave()
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


def deep_stack(fn: Callable[P, R]) -> Callable[P, R]:
    """``fn`` run by :func:`on_deep_stack`."""
    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        return on_deep_stack(fn, *args, **kwargs)
    return wrapper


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
