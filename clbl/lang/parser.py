"""Parse shader source into the AST (lark LALR grammar + a transformer).

Lark's own exceptions never escape: they are turned into located
:class:`ShaderSyntaxError` / :class:`UnsupportedError` with a caret.
"""

from __future__ import annotations

import functools
from pathlib import Path

import lark
from lark import Lark, Token, Transformer, v_args

from clbl.lang import ast
from clbl.lang.errors import ShaderError, ShaderSyntaxError, Span, UnsupportedError

GRAMMAR = Path(__file__).with_name("shader.lark")
# The front end takes about 1 s per 100 KiB of statements (and the OpenCL compiler more):
# a larger file is not a shader someone wrote, and would cost minutes and gigabytes.
MAX_SOURCE_BYTES = 256 << 10

# Words of GLSL (and common neighbours) that clbl's subset deliberately lacks,
# with the reason shown to the user.
UNSUPPORTED_WORDS = {
    "while": "while loops are not supported; use a for loop with constant bounds",
    "do": "do-while loops are not supported; use a for loop with constant bounds",
    "break": "'break' is not supported; loops must run a constant number of times",
    "continue": "'continue' is not supported; use an if inside the loop body",
    "switch": "switch statements are not supported; use if/else",
    "case": "switch statements are not supported; use if/else",
    "discard": "'discard' is not supported",
    "struct": "structs are not supported",
    "uniform": "uniforms are not supported; shader inputs are the parameters of the entry function",
    "out": "'out' parameters are not supported; return a value instead",
    "inout": "'inout' parameters are not supported; return a value instead",
    "sampler2D": "samplers and textures are not supported",
    "sampler3D": "samplers and textures are not supported",
    "samplerCube": "samplers and textures are not supported",
    "double": "double precision is not supported; use float",
    "uint": "unsigned integers are not supported; use int",
    "precision": "precision qualifiers are not supported",
    "highp": "precision qualifiers are not supported",
    "mediump": "precision qualifiers are not supported",
    "lowp": "precision qualifiers are not supported",
    "layout": "layout qualifiers are not supported",
}
for _n in (2, 3, 4):
    for _prefix in ("mat", "ivec", "bvec", "uvec", "dvec"):
        UNSUPPORTED_WORDS[f"{_prefix}{_n}"] = f"type '{_prefix}{_n}' is not supported (scalars and vec2/3/4 only)"

UNEXPECTED_CHARS = {
    "#": "preprocessor directives (#version, #define, ...) are not supported",
    "[": "arrays and indexing are not supported",
    "]": "arrays and indexing are not supported",
    "^": "bitwise operators are not supported",
    "&": "bitwise operators are not supported",
    "|": "bitwise operators are not supported",
    "~": "bitwise operators are not supported",
    '"': "strings are not supported",
}

TOKEN_NAMES = {
    "SEMICOLON": "';'", "LPAR": "'('", "RPAR": "')'", "LBRACE": "'{'", "RBRACE": "'}'",
    "COMMA": "','", "DOT": "'.'", "COLON": "':'", "QMARK": "'?'", "NAME": "a name",
    "TYPE": "a type", "FLOAT": "a number", "INT": "a number", "ASSIGN_OP": "an assignment", "EQUALS": "'='",
    "MUL_OP": "an operator", "ADD_OP": "an operator", "REL_OP": "an operator",
    "EQ_OP": "an operator", "AND": "'&&'", "OR": "'||'", "$END": "end of file",
}


@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    # The basic lexer: keywords are never identifiers, whatever the parser state.
    return Lark(GRAMMAR.read_text(), parser="lalr", lexer="basic", propagate_positions=True,
                maybe_placeholders=True)


def _span_of(filename: str, source: str, item) -> Span:
    return Span(filename, item.line, item.column, item.end_line, item.end_column, source)


@v_args(meta=True)
class _Build(Transformer):
    """Turns lark's parse tree into :mod:`clbl.lang.ast` nodes."""

    def __init__(self, filename: str, source: str):
        super().__init__()
        self.filename, self.source = filename, source

    def _sp(self, meta) -> Span:
        if getattr(meta, "empty", True):
            return ast.NO_SPAN
        return _span_of(self.filename, self.source, meta)

    def _tok(self, token: Token) -> Span:
        return _span_of(self.filename, self.source, token)

    # top level
    def start(self, meta, items):
        return ast.Program(tuple(items), self.filename, self.source, self._sp(meta))

    def global_decl(self, meta, children):
        type_name, *inits = children[1:]
        return [ast.GlobalConst(ast.Declare(type_name, n, e, True, sp), sp) for n, e, sp in inits]

    def function(self, meta, children):
        return_type, name, params, body = children
        return ast.Function(return_type, str(name), tuple(params or ()), body, self._sp(meta))

    def params(self, meta, children):
        return list(children)

    def no_params(self, meta, children):
        return []

    def param(self, meta, children):
        _in, type_name, name = children
        return ast.Param(type_name, str(name), self._sp(meta))

    def type_name(self, meta, children):
        return str(children[0])

    # statements
    def block(self, meta, children):
        body = []
        for child in children:
            body.extend(child if isinstance(child, list) else [child])
        return ast.Block(tuple(body), self._sp(meta))

    def local_decl(self, meta, children):
        const, type_name, *inits = children
        return [ast.Declare(type_name, n, e, const is not None, sp) for n, e, sp in inits]

    def var_init(self, meta, children):
        name, _equals, init = children
        return (str(name), init, self._sp(meta))

    def assignment(self, meta, children):
        (name, fields), op, value = children
        return ast.Assign(name, fields, str(op), value, self._sp(meta))

    def incdec(self, meta, children):
        first, second = children
        (name, fields), op = (first, second) if isinstance(first, tuple) else (second, first)
        one = ast.Literal(1, "int", span=self._sp(meta))
        return ast.Assign(name, fields, "+=" if op == "++" else "-=", one, self._sp(meta))

    def lvalue(self, meta, children):
        name, fields = children
        return (str(name), str(fields) if fields is not None else "")

    def expr_stmt(self, meta, children):
        return ast.ExprStmt(children[0], self._sp(meta))

    def if_stmt(self, meta, children):
        cond, then, otherwise = children
        return ast.If(cond, _as_stmt(then), _as_stmt(otherwise), self._sp(meta))

    def for_stmt(self, meta, children):
        init, cond, step, body = children
        return ast.For(_as_stmt(init), cond, _as_stmt(step), _as_stmt(body), self._sp(meta))

    def return_stmt(self, meta, children):
        return ast.Return(children[0], self._sp(meta))

    def empty_stmt(self, meta, children):
        return ast.Block((), self._sp(meta))

    # expressions
    def conditional(self, meta, children):
        return ast.Conditional(*children, span=self._sp(meta))

    def binary(self, meta, children):
        left, op, right = children
        return ast.Binary(str(op), left, right, span=self._sp(meta))

    def unary(self, meta, children):
        op, operand = children
        return ast.Unary(str(op), operand, span=self._sp(meta))

    def swizzle(self, meta, children):
        base, name = children
        return ast.Swizzle(base, str(name), span=self._sp(meta))

    def call(self, meta, children):
        name, args = children
        return ast.Call(str(name), tuple(args or ()), span=self._sp(meta))

    def construct(self, meta, children):
        type_name, args = children
        return ast.Construct(str(type_name), tuple(args or ()), span=self._sp(meta))

    def args(self, meta, children):
        return list(children)

    def var(self, meta, children):
        return ast.Var(str(children[0]), span=self._sp(meta))

    def float_lit(self, meta, children):
        text = str(children[0]).rstrip("fF")
        return ast.Literal(float(text), "float", span=self._sp(meta))

    def int_lit(self, meta, children):
        token = children[0]
        text = str(token).rstrip("uU")
        # GLSL's integer literals: 0x hexadecimal, a leading 0 octal (017 is 15), else decimal
        hexadecimal = text.lower().startswith("0x")
        base = 16 if hexadecimal else 8 if len(text) > 1 and text[0] == "0" else 10
        digits = (text[2:] if hexadecimal else text).lstrip("0")
        if base == 8 and any(c in "89" for c in digits):
            raise ShaderSyntaxError(
                f"invalid octal literal {text}: a leading 0 makes an integer octal in GLSL "
                f"(digits 0-7); write {digits} for decimal", self._tok(token))
        # a long digit string is out of range whatever its value (and int() of thousands
        # of digits is refused by Python itself)
        value = int(text, base) if len(digits) <= 12 else 2**63
        if value > 2**31 - 1:
            raise UnsupportedError(f"integer literal {text} does not fit in a 32-bit int",
                                   self._tok(token))
        return ast.Literal(value, "int", span=self._sp(meta))

    def bool_lit(self, meta, children):
        return ast.Literal(str(children[0]) == "true", "bool", span=self._sp(meta))


def _as_stmt(item):
    """A declaration list in statement position (``if (c) float x;``) becomes a block."""
    if isinstance(item, list):
        return ast.Block(tuple(item), item[0].span if item else ast.NO_SPAN)
    return item


def _check_words(tokens, filename: str, source: str):
    for token in tokens:
        if token.type == "NAME" and str(token) in UNSUPPORTED_WORDS:
            raise UnsupportedError(UNSUPPORTED_WORDS[str(token)], _span_of(filename, source, token))
        yield token


def _syntax_error(exc: lark.exceptions.LarkError, filename: str, source: str) -> ShaderError:
    if isinstance(exc, lark.exceptions.UnexpectedCharacters):
        span = Span(filename, exc.line, exc.column, exc.line, exc.column + 1, source)
        char = source[exc.pos_in_stream] if 0 <= exc.pos_in_stream < len(source) else "?"
        if source.startswith("/*", exc.pos_in_stream):
            return ShaderSyntaxError("unterminated /* block comment", span)
        if char in UNEXPECTED_CHARS:
            return UnsupportedError(UNEXPECTED_CHARS[char], span)
        return ShaderSyntaxError(f"unexpected character {char!r}", span)
    if isinstance(exc, lark.exceptions.UnexpectedToken):
        token = exc.token
        if token.type == "$END":
            lines = source.rstrip().split("\n")  # point after the last real text
            line = len(lines)
            col = len(lines[-1]) + 1
            span = Span(filename, line, max(col - 1, 1), line, col, source)
            return ShaderSyntaxError("unexpected end of file (missing '}' or ';'?)", span)
        span = _span_of(filename, source, token)
        start = token.start_pos or 0
        for at in (start, start - 1):  # "x /* ..." lexes as '/' then '*'
            if at >= 0 and source.startswith("/*", at):
                span = Span(filename, token.line, token.column - (start - at), token.line,
                            token.column - (start - at) + 2, source)
                return ShaderSyntaxError("unterminated /* block comment", span)
        expected = sorted({TOKEN_NAMES.get(e, f"'{e.lower()}'") for e in exc.expected})
        hint = ", ".join(expected[:6]) + (", ..." if len(expected) > 6 else "")
        return ShaderSyntaxError(f"unexpected {str(token)!r}; expected {hint}", span)
    return ShaderSyntaxError(str(exc).splitlines()[0])


def parse(source: str, filename: str = "<string>") -> ast.Program:
    """Parse shader source; raises :class:`ShaderError` subclasses only."""
    if len(source) > MAX_SOURCE_BYTES:
        raise too_large(filename, len(source.encode("utf-8", "replace")))
    # A lone CR ends a line in GLSL; lark and spans count "\n" only.
    source = source.replace("\r\n", "\n").replace("\r", "\n")
    source = source.removeprefix("\ufeff")  # a byte-order mark some editors write
    parser = _lark()
    try:
        # Lex once up front so unsupported words are reported at their own
        # position rather than as a confusing error at the next token.
        for _ in _check_words(parser.lex(source), filename, source):
            pass
        tree = parser.parse(source)
    except ShaderError:
        raise
    except RecursionError:
        raise too_deep(filename, source) from None
    except lark.exceptions.UnexpectedInput as exc:
        raise _syntax_error(exc, filename, source) from None
    except lark.exceptions.LarkError as exc:
        raise _syntax_error(exc, filename, source) from None
    try:
        program = _Build(filename, source).transform(tree)
    except lark.exceptions.VisitError as exc:
        if isinstance(exc.orig_exc, ShaderError):
            raise exc.orig_exc from None
        if isinstance(exc.orig_exc, RecursionError):
            raise too_deep(filename, source) from None
        raise
    except RecursionError:
        raise too_deep(filename, source) from None
    return _flatten_globals(program)


def too_deep(filename: str, source: str) -> UnsupportedError:
    return UnsupportedError("the shader is nested too deeply for clbl",
                            Span(filename, 1, 1, 1, 2, source))


def _flatten_globals(program: ast.Program) -> ast.Program:
    items = []
    for item in program.items:
        items.extend(item if isinstance(item, list) else [item])
    return program.replace(items=tuple(items))


def too_large(filename: str, size: int | None = None) -> UnsupportedError:
    """The file is too large to be a shader (``size`` in bytes, where known)."""
    known = f" ({size / 1024:.0f} KiB)" if size else ""
    return UnsupportedError(f"the shader is larger than {MAX_SOURCE_BYTES >> 10} KiB{known}, "
                            "the most clbl reads", filename=filename)


def parse_file(path: str | Path) -> ast.Program:
    path = Path(path)
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SOURCE_BYTES + 1)  # bounded: the path may be /dev/zero
            if len(data) > MAX_SOURCE_BYTES:
                size = path.stat().st_size  # 0 for a device or a pipe: unknown
                raise too_large(str(path), size)
    except OSError as exc:
        raise ShaderError(f"cannot read shader: {exc.strerror or exc}",
                          filename=str(path)) from None
    return parse(decode(data, str(path)), str(path))


def decode(data: bytes, filename: str) -> str:
    """UTF-8 source text; an invalid byte is a syntax error at its line and column."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        text = data.decode("utf-8", "replace").replace("\r\n", "\n").replace("\r", "\n")
        before = data[:exc.start].decode("utf-8", "replace")
        before = before.replace("\r\n", "\n").replace("\r", "\n")
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        span = Span(filename, line, column, line, column + 1, text)
        raise ShaderSyntaxError(f"invalid UTF-8 byte 0x{data[exc.start]:02x}: shaders are "
                                "UTF-8 text", span) from None
