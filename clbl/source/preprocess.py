"""The GLSL preprocessor (GLSL ES 3.00 §3.4, GLSL 4.60 §3.3) on pcpp, a C99 preprocessor.

What GLSL keeps of C's preprocessor pcpp does as C does: object-like and function-like
``#define`` (multi-line with ``\\``, ``#undef``, ``##``), ``#if``/``#ifdef``/``#ifndef``/``#elif``/
``#else``/``#endif`` with ``defined`` and integer expressions, ``#include`` (the
GL_GOOGLE_include_directive and GL_ARB_shading_language_include extensions, lygia and Godot
shaders use it) searched next to the including file and then in the include directories.
Where GLSL differs from C this module decides, as glslang does (tests/test_preprocess.py holds
it to ``glslangValidator -E``):

- ``#version N [es|core|compatibility]`` is read and removed; it must come before anything but
  comments and white space, and sets ``__VERSION__`` and, for ES, ``GL_ES`` and
  ``GL_FRAGMENT_PRECISION_HIGH``.  Without one the defaults of the shader's convention apply
  (``PreprocessOptions.predefined``);
- ``#extension name : behavior`` is recorded, ``#pragma`` and ``#line`` are accepted, ``#error``
  is an error at its line, and any other directive is an unknown directive;
- ``__FILE__`` is the source-string number 0 and ``__LINE__`` the line; C's ``__DATE__``,
  ``__TIME__`` and ``__COUNTER__`` do not exist; names starting ``GL_`` cannot be defined;
- an undefined name in an ``#if`` expression is an error in the ES profile and 0 elsewhere;
- there are no trigraphs (``??=`` is two question marks and an equals sign);
- ``#include "res://path"`` (Godot) is searched as ``path`` in the include directories, and
  ``#include './path';`` (vite-plugin-glsl, in three.js projects) as ``#include "./path"``.

Every character of the output keeps where it came from, so an error anywhere later points at
the file and line the user wrote: a macro's expansion at its invocation, with the macro named.
"""

from __future__ import annotations

import bisect
import io
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import pcpp

from clbl.source.errors import ShaderError, ShaderSyntaxError, Span, UnsupportedError
from clbl.source.files import MAX_SOURCE_BYTES, SourceFile, read_source, too_large

MAX_INCLUDE_DEPTH = 32
# tokens through macro expansion, counted as pcpp rescans them (a heavy real shader: tens of
# thousands); more is a macro bomb, and pcpp splices lists: the cost grows with its square
MAX_EXPANSION_TOKENS = 300_000
_LINE_BREAKS = re.compile("[\x1c\x1d\x1e\x85\u2028\u2029]")  # str.splitlines() breaks there
_TRIGRAPH = re.compile(r"\?\?(?=[=/'()!<>\-])")
_VERSIONS = {100: "es", 110: "", 120: "", 130: "", 140: "", 150: "core", 300: "es", 310: "es",
             320: "es", 330: "core", 400: "core", 410: "core", 420: "core", 430: "core",
             440: "core", 450: "core", 460: "core"}
_WHITESPACE = ("CPP_WS", "CPP_LINECONT")


@dataclass(frozen=True)
class Version:
    """The ``#version`` of a shader (``explicit``: written in it, else its convention's)."""

    number: int = 100
    profile: str = "es"  # "es", "core", "compatibility" or "" (desktop before 1.50)
    explicit: bool = False

    @property
    def es(self) -> bool:
        return self.profile == "es"

    @property
    def line(self) -> str:
        return f"#version {self.number}" + (f" {self.profile}" if self.profile else "")

    def macros(self) -> dict[str, str]:
        """The predefined macros of this version (GLSL ES 3.00 §3.4, GLSL 4.60 §3.3)."""
        out = {"__VERSION__": str(self.number)}
        if self.es:
            out |= {"GL_ES": "1", "GL_FRAGMENT_PRECISION_HIGH": "1"}
        return out


@dataclass(frozen=True)
class PreprocessOptions:
    """``defines``: NAME → replacement text (``-D NAME=VALUE``; ``"1"`` for ``-D NAME``);
    ``include_dirs``: searched, in order, after the including file's own directory;
    ``version``: the version a shader without ``#version`` is read as (its convention's);
    ``predefined``: more macros the convention defines (Godot's renderer names)."""

    defines: Mapping[str, str] = field(default_factory=dict)
    include_dirs: tuple[Path, ...] = ()
    version: Version = Version()
    predefined: Mapping[str, str] = field(default_factory=dict)
    lenient: bool = False  # an undefined name in #if is 0 even in ES (a first look)


@dataclass(frozen=True)
class Include:
    """One ``#include`` resolved: the file that said it, what it said, and the file read."""

    includer: str
    spec: str
    path: str


@dataclass(frozen=True)
class _Origin:
    file: SourceFile
    line: int
    column: int
    end_column: int
    macro: str = ""


@dataclass
class Preprocessed:
    """The text the parser reads, with the way back to the files the user wrote."""

    text: str
    main: SourceFile
    version: Version
    extensions: tuple[tuple[str, str], ...] = ()
    includes: tuple[Include, ...] = ()
    _starts: list[int] = field(default_factory=list, repr=False)  # output offset per token
    _origins: list[_Origin] = field(default_factory=list, repr=False)

    def __post_init__(self):
        self._out = SourceFile("<preprocessed>", self.text)

    def same_output(self, other: "Preprocessed") -> bool:
        """Whether the parser reads the same from both: the same text from the same places
        (the parse, its spans included, depends on nothing else)."""
        return (self.text == other.text and self.main is other.main
                and self._starts == other._starts and self._origins == other._origins)

    def origin(self, line: int, column: int, end: bool = False) -> _Origin | None:
        """Where the character at output (line, column) came from; ``end``: the character
        before it (an exclusive end)."""
        if not self._starts:
            return None
        starts = self._out.line_starts
        offset = starts[min(line, len(starts)) - 1] + column - 1 - (1 if end else 0)
        i = bisect.bisect_right(self._starts, offset) - 1
        return self._origins[max(i, 0)]

    def span(self, line: int, column: int, end_line: int, end_column: int) -> Span:
        """The span in the user's files of output positions (lark's, 1-based, end exclusive)."""
        start = self.origin(line, column)
        if start is None:
            return self.main.span(1, 1)
        end = self.origin(end_line, end_column, end=True)
        if end is None or end.file is not start.file or end.line != start.line or (
                end.macro != start.macro) or end.end_column < start.column:
            end_column = start.end_column
        else:
            end_column = end.end_column
        return start.file.span(start.line, start.column, start.line, end_column, start.macro)

    @property
    def files(self) -> list[SourceFile]:
        """The main file, then every included file, once each."""
        seen = {id(self.main): self.main}
        for o in self._origins:
            seen.setdefault(id(o.file), o.file)
        return list(seen.values())


class _Lexed:
    """A file as pcpp lexes it (trailing white space of each line dropped), to turn its
    token offsets into the file's lines and columns."""

    def __init__(self, file: SourceFile):
        self.file = file
        self.text = "\n".join(line.rstrip() for line in file.text.split("\n"))
        self.starts = (0,) + tuple(m.end() for m in re.finditer("\n", self.text))

    def position(self, offset: int) -> tuple[int, int]:
        line = bisect.bisect_right(self.starts, offset)
        return line, offset - self.starts[line - 1] + 1


_VITE_INCLUDE = re.compile(r"^(\s*#\s*include\s+)'([^'\n]*)'(\s*);?", re.M)


def standard_includes(text: str) -> str:
    """``text`` with vite-plugin-glsl's ``#include './path';`` spelled ``#include "./path"``,
    column for column, as that build step hands the shader to a driver (the GL test harness)."""
    return _VITE_INCLUDE.sub(lambda m: f'{m[1]}"{m[2]}"{m[3]}' + (" " if m[0].endswith(";")
                                                                  else ""), text)


def _retyped(token, kind: str, value: str):
    """A copy of the lexer's ``token`` with another type and text."""
    new = token.__class__()
    new.__dict__.update(token.__dict__)
    new.type, new.value = kind, value
    return new


class _GLSLPreprocessor(pcpp.Preprocessor):
    """pcpp with GLSL's directives, predefined macros and errors (see the module's docs)."""

    def __init__(self, main: SourceFile, key: str, options: PreprocessOptions):
        super().__init__()
        self.rewrite_paths: list = []  # token sources stay the keys of self.lexed
        self.expand_filemacro = self.expand_countermacro = False
        self.auto_pragma_once_enabled = False  # GLSL has no #pragma once; guards work as in C
        for name in ("__DATE__", "__TIME__", "__PCPP__"):
            self.undef(name)
        self.lexed: dict[str, _Lexed] = {key: _Lexed(main)}
        self.main_key = key
        self.version = options.version
        self.lenient = options.lenient
        self.extensions: list[tuple[str, str]] = []
        self.includes: list[Include] = []
        self.work = 0
        self.included_bytes = 0
        self._spec = ""
        self.path = [str(d) for d in options.include_dirs]
        self._predefine({"__FILE__": "0"} | options.version.macros() | dict(options.predefined))
        for name, value in options.defines.items():
            self._define_option(name, value)

    def _predefine(self, macros: Mapping[str, str]):
        for name, value in macros.items():
            self.define(f"{name} {value}")

    def _define_option(self, name: str, value: str):
        if not re.fullmatch(r"[A-Za-z_]\w*", name):
            raise ShaderError(f"-D {name}: a macro name is a letter or '_' then letters, digits "
                              "and '_'")
        if name.startswith("GL_"):
            raise ShaderError(f"-D {name}: names starting with 'GL_' are reserved by GLSL")
        if "\n" in value:
            raise ShaderError(f"-D {name}: the value must be one line")
        self.define(f"{name} {value}")

    # --- locations ------------------------------------------------------------------
    def _file(self, key: str) -> _Lexed:
        return self.lexed.get(key) or self.lexed[self.main_key]

    def at_token(self, tok, message: str, cls=ShaderSyntaxError) -> ShaderError:
        lexed = self._file(getattr(tok, "source", self.main_key))
        line = getattr(tok, "lineno", 1)
        text = lexed.file.line_text(line)
        start = len(text) - len(text.lstrip()) + 1
        return cls(message, lexed.file.span(line, start, line, max(len(text) + 1, start + 1)))

    def _directive_error(self, message: str, cls=ShaderSyntaxError) -> ShaderError:
        if self.lastdirective is not None:
            return self.at_token(self.lastdirective, message, cls)
        return cls(message, self.lexed[self.main_key].file.span(1, 1))

    # --- pcpp's hooks ---------------------------------------------------------------
    def on_error(self, file, line, msg):
        msg = " ".join(str(msg).split())  # one line (pcpp quotes whole directive lines)
        key = file if file in self.lexed else self.main_key
        if line and file in self.lexed:
            tok = type("T", (), {"source": key, "lineno": line})()
            raise self.at_token(tok, msg[0].lower() + msg[1:])
        raise self._directive_error(msg[0].lower() + msg[1:])

    def on_file_open(self, is_system_include, includepath):
        if self.include_depth >= MAX_INCLUDE_DEPTH:
            raise self._directive_error(f"#include nested more than {MAX_INCLUDE_DEPTH} deep "
                                        "(does a file include itself?)", UnsupportedError)
        if not os.path.isfile(includepath):
            raise FileNotFoundError(includepath)
        rel = os.path.relpath(includepath)
        name = includepath if rel.startswith("..") else rel
        file = read_source(includepath, name)
        self.included_bytes += len(file.text)
        if self.included_bytes > MAX_SOURCE_BYTES:
            raise too_large(name)
        self.lexed[os.path.abspath(includepath)] = _Lexed(file)
        includer = self._file(getattr(self.lastdirective, "source", self.main_key)).file.name
        self.includes.append(Include(includer, self._spec, name))
        return io.StringIO(_safe(file))

    def on_include_not_found(self, is_malformed, is_system_include, curdir, includepath):
        if is_malformed:
            raise self._directive_error(f"malformed #include {includepath}: write "
                                        '#include "file" or #include <file>')
        dirs = ([curdir] if curdir else []) + self.path
        where = ", ".join(dirs) if dirs else "no directories"
        raise self._directive_error(
            f"cannot find include file {includepath!r} (searched {where}); add its directory "
            "with -I DIR (YAML: source.include)")

    def include(self, tokens, original_line):
        spec = "".join(t.value for t in tokens).strip()
        self._spec = spec.strip('"<>')
        if tokens and tokens[0].type == self.t_STRING and tokens[0].value.startswith('"res://'):
            tokens = [_retyped(tokens[0], self.t_STRING, '"' + tokens[0].value[len('"res://'):])
                      ] + list(tokens[1:])
        elif tokens and tokens[0].type == "CPP_CHAR" and tokens[0].value.startswith("'") and all(
                t.value == ";" or not t.value.strip() for t in tokens[1:]):
            # vite-plugin-glsl's (three.js projects): #include './chunk.glsl'; is "chunk.glsl"
            self._spec = spec.strip("';").strip()
            tokens = [_retyped(tokens[0], self.t_STRING, '"' + tokens[0].value[1:-1] + '"')]
        yield from super().include(tokens, original_line)

    def on_directive_handle(self, directive, toks, ifpassthru, precedingtoks):
        # (pcpp calls this for every directive, those of skipped groups too; a #define or #undef
        # is checked where pcpp carries it out, define() and undef(), as the C and GLSL
        # preprocessors check a skipped group's directives for nothing but their names)
        super().on_directive_handle(directive, toks, ifpassthru, precedingtoks)
        self._directive = directive
        if directive.value in ("ifdef", "ifndef") and (not toks or toks[0].type != self.t_ID):
            raise self.at_token(directive, f"#{directive.value} needs a macro name")
        if directive.value in ("if", "elif") and not toks:
            raise self.at_token(directive, f"#{directive.value} needs an expression")
        if directive.value == "include" and not toks:
            raise self.at_token(directive, '#include needs a file: #include "file"')
        return True

    def define(self, tokens):
        if isinstance(tokens, str):  # (the predefined macros and -D: checked where given)
            return super().define(tokens)
        self._check_macro(self._directive, tokens)
        if self._directive.value == "define" and tokens[0].value in self.macros:
            self._redefinition(self._directive, tokens)
        return super().define(tokens)

    def undef(self, tokens):
        if isinstance(tokens, str):
            return super().undef(tokens)
        self._check_macro(self._directive, tokens)
        return super().undef(tokens)

    def _check_macro(self, directive, toks) -> None:
        """A #define or #undef (``directive``) names a macro GLSL lets a shader change."""
        if not toks or toks[0].type != self.t_ID:
            raise self.at_token(directive, f"#{directive.value} needs a macro name")
        name = toks[0].value
        if name.startswith("GL_"):
            raise self.at_token(directive, f"#{directive.value} {name}: names starting with "
                                           "'GL_' are reserved by GLSL")
        if name in ("defined", "__LINE__", "__FILE__", "__VERSION__"):
            raise self.at_token(directive, f"#{directive.value} {name}: {name!r} is "
                                           "predefined and cannot be changed")

    def _redefinition(self, directive, toks):
        """GLSL (as C) allows a macro's #define again only with the same replacement."""
        name = toks[0].value
        old = self.macros[name]
        rest = list(toks[1:])
        arglist = None
        if rest and rest[0].value == "(":  # (no space before it: a function-like macro)
            close = next((i for i, t in enumerate(rest) if t.value == ")"), len(rest) - 1)
            arglist = [t.value for t in rest[1:close] if t.type == self.t_ID]
            rest = rest[close + 1:]
        new_body = [t.value for t in rest if t.type not in self.t_WS]
        old_body = [t.value for t in old.value if t.type not in self.t_WS]
        if (new_body, arglist) != (old_body, old.arglist or (None if old.arglist is None
                                                            else [])):
            where = "with -D" if getattr(old, "source", None) in (None, "") else (
                f"at line {old.lineno}" if old.source == directive.source else
                f"in {self._file(old.source).file.name}:{old.lineno}")
            raise self.at_token(directive, f"macro {name} redefined with another replacement "
                                           f"(it was defined {where}); #undef it first, or "
                                           f"wrap the default in #ifndef {name}")

    def on_unknown_macro_in_expr(self, ident):
        if self.version.es and not self.lenient:
            raise self._directive_error(
                f"{ident!r} is not a macro: GLSL ES does not read an undefined name in #if as 0 "
                f"(define it with -D {ident}=VALUE, or test it with defined({ident}))")
        return 0

    def on_unknown_macro_function_in_expr(self, ident):
        raise self._directive_error(f"{ident}(...) in #if is not a function-like macro")

    def on_directive_unknown(self, directive, toks, ifpassthru, precedingtoks):
        self.lastdirective = directive
        words = "".join(t.value for t in toks).strip()
        name = directive.value
        if name == "version":
            self._version(directive, toks)
        elif name == "extension":
            m = re.fullmatch(r"(\w+)\s*:\s*(\w+)", words)
            if m is None or m[2] not in ("require", "enable", "warn", "disable"):
                raise self.at_token(directive, "#extension takes 'name : behavior' (behavior "
                                               "require, enable, warn or disable)")
            self.extensions.append((m[1], m[2]))
        elif name == "error":
            raise self.at_token(directive, f"#error {words}", ShaderError)
        elif name not in ("pragma", "line"):
            raise self.at_token(directive, f"unknown preprocessor directive #{name}")
        return True

    def _version(self, directive, toks):
        if directive.source != self.main_key or not _only_comments_before(
                self._file(directive.source).file.text, directive.lineno):
            raise self.at_token(directive, "#version must come first, before anything but "
                                           "comments and white space")
        words = [t.value for t in toks if t.type not in self.t_WS]
        number = int(words[0]) if words and words[0].isdigit() else None
        profile = words[1] if len(words) > 1 else "es" if number == 100 else ""
        if number not in _VERSIONS or len(words) > 2 or profile not in (
                "es", "core", "compatibility", "") or (profile == "es") != (_VERSIONS[number] == "es"):
            known = ", ".join(f"{n}{' es' if p == 'es' and n != 100 else ''}" for n, p in _VERSIONS.items())
            raise self.at_token(directive, f"#version {' '.join(words)} is not a GLSL version "
                                           f"(known: {known})")
        self.version = Version(number, profile, explicit=True)
        for name in ("GL_ES", "GL_FRAGMENT_PRECISION_HIGH", "__VERSION__"):
            self.undef(name)
        self._predefine(self.version.macros())

    def expand_macros(self, tokens, expanding_from=[]):
        self.work += len(tokens)
        if self.work > MAX_EXPANSION_TOKENS:
            raise self._directive_error(
                f"macro expansion grows past {MAX_EXPANSION_TOKENS} tokens (a macro that "
                "expands to several copies of another, many times over?)", UnsupportedError)
        self._no_empty_argument(tokens)
        return super().expand_macros(tokens, expanding_from)

    def _no_empty_argument(self, tokens):
        """``F()`` for a one-parameter macro: C99 passes an empty argument, GLSL (glslang)
        refuses it."""
        code = [t for t in tokens if t.type not in self.t_WS]
        for i in range(len(code) - 2):
            macro = self.macros.get(code[i].value) if code[i].type == self.t_ID else None
            if macro is not None and macro.arglist is not None and len(macro.arglist) == 1 \
                    and not macro.variadic and code[i + 1].value == "(" and code[i + 2].value == ")":
                raise self.at_token(code[i], f"macro {code[i].value} takes 1 argument, "
                                             "given none")


def _safe(file: SourceFile) -> str:
    """The text handed to pcpp: positions unchanged, no trigraphs, and none of the line
    breaks str.splitlines() knows and GLSL does not (they are white space, as \\f and \\v)."""
    text = _LINE_BREAKS.sub(" ", file.text.replace("\v", " ").replace("\f", " "))
    return _TRIGRAPH.sub("? ", text)


def _only_comments_before(text: str, line: int) -> bool:
    before = "\n".join(text.split("\n")[:line - 1])
    before = re.sub(r"/\*.*?\*/", " ", before, flags=re.S)
    before = re.sub(r"//[^\n]*", " ", before)
    return not before.strip()


class _Mapper:
    """Each output token's origin: its own place, or for a macro's replacement text the
    invocation it replaced (found on the invocation's line after the text before it)."""

    def __init__(self, pp: _GLSLPreprocessor):
        self.pp = pp
        self.last: tuple | None = None  # (lexed, line, end column) of the last placed token
        self.invocation: _Origin | None = None
        self.invocation_key: tuple | None = None

    def origin(self, tok) -> _Origin:
        lexed = self.pp._file(tok.source)
        value = str(tok.value)
        macros = getattr(tok, "expanded_from", None) or []
        line, col = self._own_position(lexed, tok, value)
        if not macros:
            self.invocation = None
            return self._placed(lexed, line, col, col + len(value))
        if line == tok.lineno and (self.invocation is None or col >= self.invocation.column):
            origin = self._placed(lexed, line, col, col + len(value), macros[-1])
            if self.invocation and col > self.invocation.end_column:
                self.invocation = None  # the next invocation on this line has begun
            return origin
        key = (id(lexed), tok.lineno, macros[-1])
        if self.invocation is None or self.invocation_key != key:
            self.invocation = self._find_invocation(lexed, tok.lineno, macros[-1])
            self.invocation_key = key
        return self.invocation

    @staticmethod
    def _own_position(lexed: _Lexed, tok, value: str) -> tuple[int, int]:
        pos = getattr(tok, "lexpos", -1)
        if 0 <= pos < len(lexed.text) and (lexed.text.startswith(value, pos) or value.isdigit()):
            return lexed.position(pos)
        return -1, -1

    def _placed(self, lexed, line, col, end, macro: str = "") -> _Origin:
        if line < 0:  # a token made by the preprocessor itself: after the last one placed
            lx, line, col = self.last if self.last else (lexed, 1, 1)
            return _Origin(lx.file, line, col, col + 1, macro)
        self.last = (lexed, line, end)
        return _Origin(lexed.file, line, col, end, macro)

    def _find_invocation(self, lexed: _Lexed, line: int, name: str) -> _Origin:
        text = lexed.file.line_text(line)
        after = self.last[2] - 1 if self.last and self.last[0] is lexed and self.last[1] == line \
            else 0
        m = re.compile(rf"\b{re.escape(name)}\b").search(text, after) or re.compile(
            rf"\b{re.escape(name)}\b").search(text)
        start = m.start() if m else after
        end = m.end() if m else start + 1
        macro = self.pp.macros.get(name)
        if m and macro is not None and macro.arglist is not None:
            end = _close_paren(text, end)
        self.last = (lexed, line, end + 1)
        return _Origin(lexed.file, line, start + 1, end + 1, name)


def _close_paren(text: str, at: int) -> int:
    """The index after the ``)`` closing the argument list starting at or after ``at``."""
    depth = 0
    for i in range(at, len(text)):
        if text[i] == "(":
            depth += 1
        elif text[i] == ")":
            depth -= 1
            if depth == 0:
                return i + 1
        elif depth == 0 and not text[i].isspace():
            return at
    return len(text)


def preprocess(main: SourceFile, options: PreprocessOptions = PreprocessOptions(),
               path: str | Path | None = None) -> Preprocessed:
    """Preprocess ``main`` (read from ``path``, whose directory is searched first for its
    quoted includes); raises :class:`ShaderError` subclasses only."""
    key = os.path.abspath(path) if path is not None else main.name
    pp = _GLSLPreprocessor(main, key, options)
    if path is not None:
        pp.temp_path.insert(0, os.path.dirname(key))
    mapper = _Mapper(pp)
    pieces: list[str] = []
    starts: list[int] = []
    origins: list[_Origin] = []
    offset = 0
    try:
        for tok in pp.parsegen(_safe(main), main.name, key):
            value = str(tok.value)
            if tok.type not in _WHITESPACE and value.strip():
                starts.append(offset)
                origins.append(mapper.origin(tok))
            pieces.append(value)
            offset += len(value)
            if offset > 4 * MAX_SOURCE_BYTES:
                raise UnsupportedError(
                    f"the preprocessed shader is larger than {4 * MAX_SOURCE_BYTES >> 10} KiB",
                    origins[-1].file.span(origins[-1].line, origins[-1].column))
    except RecursionError:
        raise UnsupportedError("macros nest too deeply for clbl", main.span(1, 1)) from None
    except ShaderError:
        raise
    except Exception as exc:  # pcpp on input it did not foresee: located all the same
        raise pp._directive_error(f"cannot preprocess this line ({type(exc).__name__} in "
                                  "pcpp)") from None
    return Preprocessed("".join(pieces), main, pp.version, tuple(pp.extensions),
                        tuple(pp.includes), starts, origins)
