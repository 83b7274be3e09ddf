"""Source spans and the shader error hierarchy.

Every error raised for a shader, from any pass, is a :class:`ShaderError`
whose text reads ``file:line:col: kind: message`` followed by the source line
and a caret underline, so a user can find the problem without a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Span:
    """A region of a source file: 1-based line and column, end exclusive."""

    filename: str
    line: int
    column: int
    end_line: int
    end_column: int
    source: str = ""
    # the macro whose expansion produced the text (the span is then its invocation)
    macro: str = ""

    def source_line(self) -> str:
        # Lines are counted at "\n" only, like the lexer (not at \f, \v, U+2028...).
        lines = [l.rstrip("\r") for l in self.source.split("\n")]
        return lines[self.line - 1] if 0 < self.line <= len(lines) else ""

    def shown_line(self) -> str:
        """The source line as a terminal may show it (:func:`shown`)."""
        return shown(self.source_line())

    def caret(self) -> str:
        """The source line with a ``^~~~`` underline of this span (the line :func:`shown`: a
        control character is its escape, so a terminal sequence in the source does nothing)."""
        text = self.source_line()
        if not text:
            return ""
        start = max(self.column - 1, 0)
        end = self.end_column - 1 if self.end_line == self.line else len(text)
        # Tabs keep their width in the underline so the caret lines up; an escape, its own.
        pad = "".join("\t" if c == "\t" else " " * len(shown(c)) for c in text[:start])
        width = max(len(shown(text[start:end])), 1)
        return f"{shown(text)}\n{pad}^{'~' * (width - 1)}"

    def __str__(self) -> str:
        return f"{self.filename}:{self.line}:{self.column}"


def shown(text: str) -> str:
    """``text`` with each character that is neither printable nor a tab as its escape (``\\x1b``,
    ``\\u2028``): source echoed in a diagnostic cannot retitle a terminal or write to its
    clipboard."""
    return "".join(c if c.isprintable() or c == "\t" else ascii(c)[1:-1] for c in text)


class ShaderError(Exception):
    """An error in a shader's source, located at a span."""

    kind = "error"

    def __init__(self, message: str, span: Span | None = None, note: str | None = None,
                 filename: str | None = None):
        super().__init__(message)
        self.message = message
        self.span = span
        self.note = note
        # where no line is to blame (the file is unreadable or too large), the file still is
        self.filename = filename

    def __str__(self) -> str:
        where = f"{self.span}: " if self.span else (f"{self.filename}: " if self.filename else "")
        text = f"{where}{self.kind}: {self.message}"
        if self.span and self.span.caret():
            text += "\n" + self.span.caret()
        if self.note:
            text += f"\nnote: {self.note}"
        elif self.span and self.span.macro:
            text += f"\nnote: in the expansion of macro {self.span.macro!r}"
        return text


class ShaderWarning(UserWarning):
    """Something in a shader that runs, but not as its author can have meant (a float literal
    past float32's range); shown located as an error is, as ``file:line:col: warning: ...``."""

    def __init__(self, message: str, span: Span):
        super().__init__(message)
        self.message, self.span = message, span

    def __str__(self) -> str:
        caret = self.span.caret()
        return f"{self.span}: warning: {self.message}" + (f"\n{caret}" if caret else "")


class ShaderSyntaxError(ShaderError):
    kind = "syntax error"


class ShaderTypeError(ShaderError):
    kind = "type error"


class ShaderNameError(ShaderError):
    kind = "name error"


class UnsupportedError(ShaderError):
    """A construct outside clbl's GLSL subset."""

    kind = "not supported"
