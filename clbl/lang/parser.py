"""Parse preprocessed shader source into the AST (lark LALR grammar + a transformer).

The parser reads what clbl.source.preprocess made of the user's files; every span it
makes is mapped back to them.  Lark's own exceptions never escape: they are turned into
located :class:`ShaderSyntaxError` / :class:`UnsupportedError` with a caret.
"""

from __future__ import annotations

import functools
import re
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import lark
from lark import Lark, Token, Transformer, v_args

from clbl.lang import ast
from clbl.lang import types as T
from clbl.source import Preprocessed, PreprocessOptions, preprocess, read_source
from clbl.source.errors import ShaderError, ShaderSyntaxError, Span, UnsupportedError
from clbl.source.files import MAX_SYNTAX_DEPTH, deep_stack, from_text, too_deep

GRAMMAR = Path(__file__).with_name("shader.lark")

# Words of GLSL (and common neighbours) that clbl's subset deliberately lacks,
# with the reason shown to the user.
UNSUPPORTED_WORDS = {
    "discard": "'discard' is not supported",
    "double": "double precision is not supported; use float",
}
for _n in (2, 3, 4):
    for _prefix in ("dvec", "dmat"):
        UNSUPPORTED_WORDS[f"{_prefix}{_n}"] = (
            f"type '{_prefix}{_n}' is not supported: double precision; use the float types")

UNEXPECTED_CHARS = {
    "#": "'#' starts a preprocessor directive only at the start of a line",
    '"': "strings are not supported",
}

TOKEN_NAMES = {
    "SEMICOLON": "';'", "LPAR": "'('", "RPAR": "')'", "LBRACE": "'{'", "RBRACE": "'}'",
    "COMMA": "','", "DOT": "'.'", "COLON": "':'", "QMARK": "'?'", "NAME": "a name",
    "TYPE": "a type", "FLOAT": "a number", "INT": "a number", "ASSIGN_OP": "an assignment", "EQUALS": "'='",
    "MUL_OP": "an operator", "ADD_OP": "an operator", "REL_OP": "an operator",
    "EQ_OP": "an operator", "AND": "'&&'", "OR": "'||'", "$END": "end of file",
    "BAND": "'&'", "BOR": "'|'", "BXOR": "'^'", "BNOT": "'~'", "SHIFT_OP": "an operator",
    "SAMPLER": "a type", "VOID": "'void'", "PRECISION_Q": "a precision qualifier",
    "INTERPOLATION": "a qualifier", "UNIFORM": "'uniform'", "VARYING": "'varying'",
}
# the storage a global's qualifiers give it (varying and attribute are GLSL ES 1.00's in)
_STORAGE = {"const": "const", "uniform": "uniform", "in": "in", "varying": "in",
            "attribute": "in", "out": "out"}


@functools.lru_cache(maxsize=1)
def _lark() -> Lark:
    # The basic lexer: keywords are never identifiers, whatever the parser state.  A name a
    # struct declares is a type from the start of the source (GLSL wants it declared before its
    # use), as a C parser's lexer knows typedef names.
    return Lark(GRAMMAR.read_text(), parser="lalr", lexer="basic", propagate_positions=True,
                maybe_placeholders=True, lexer_callbacks={"NAME": _struct_name_as_type})


_STRUCT_NAMES: ContextVar[frozenset] = ContextVar("struct_names", default=frozenset())
_STRUCT_RE = re.compile(r"\bstruct\s+([A-Za-z_]\w*)")


def _struct_name_as_type(token: Token) -> Token:
    if token.value in _STRUCT_NAMES.get():
        return Token.new_borrow_pos("TYPE", token.value, token)
    return token


@v_args(meta=True)
class _Build(Transformer):
    """Turns lark's parse tree into :mod:`clbl.lang.ast` nodes, with spans in the user's files."""

    def __init__(self, pre: Preprocessed):
        super().__init__()
        self.pre = pre

    def _sp(self, meta) -> Span:
        if getattr(meta, "empty", True):
            return ast.NO_SPAN
        return self.pre.span(meta.line, meta.column, meta.end_line, meta.end_column)

    def _tok(self, token: Token) -> Span:
        return _token_span(self.pre, token)

    # top level
    def start(self, meta, items):
        main = self.pre.main
        return ast.Program(tuple(items), main.name, main.text, self._sp(meta), self.pre)

    def struct_decl(self, meta, children):
        _kw, name, *rest = children
        members = [c for c in rest if isinstance(c, list)]
        inits = [c for c in rest if isinstance(c, tuple)]
        fields = tuple(f for m in members for f in m)
        out: list[ast.Node] = [ast.StructDef(str(name), fields, self._sp(meta))]
        for var, dim, hints, init, sp in inits:  # struct S {...} s;
            decl = _declare(str(name), var, dim, init, False, sp)
            out.append(ast.GlobalVar(decl, "", (), sp))
        return out

    def struct_member(self, meta, children):
        type_name, *names = children
        if isinstance(type_name, _ArrayType):
            raise UnsupportedError("write a member array as 'float w[3]'", self._sp(meta))
        return [(self._array_type(type_name, dim, meta), str(n)) for n, dim in names]

    def member_name(self, meta, children):
        return children[0], children[1]

    def global_decl(self, meta, children):
        inits = [c for c in children if isinstance(c, tuple)]
        *quals, type_name = children[:len(children) - len(inits)]
        storage = self._storage(quals, meta)
        out = []
        for name, dim, hints, init, sp in inits:
            decl = _declare(type_name, name, dim, init, storage == "const", sp)
            if hints and storage != "uniform":
                raise UnsupportedError("hints (': ...') are only for uniforms", hints[0].span)
            out.append(ast.GlobalVar(decl, storage, hints, sp))
        return out

    def _storage(self, quals, meta) -> str:
        storages = [_STORAGE[q] for q in quals if q in _STORAGE]
        if len(storages) > 1:
            raise ShaderSyntaxError(f"a declaration takes one of const, uniform, in, out "
                                    f"(got {' '.join(q for q in quals if q in _STORAGE)})",
                                    self._sp(meta))
        return storages[0] if storages else ""

    def qualifier(self, meta, children):
        return str(children[0]) if isinstance(children[0], Token) else "layout"

    def layout(self, meta, children):
        return "layout"

    def layout_item(self, meta, children):
        return None

    def fn_head(self, meta, children):
        *quals, return_type, name, params = children
        if isinstance(return_type, _ArrayType):
            raise UnsupportedError(f"{name}() returns an array: not supported (return a "
                                   "vector or write to out parameters)", return_type.span)
        for q in quals:
            if q not in ("highp", "mediump", "lowp"):
                raise ShaderSyntaxError(f"a function's return type takes no '{q}' qualifier",
                                        self._sp(meta))
        return return_type, str(name), tuple(params or ()), self._sp(meta)

    def function(self, meta, children):
        (return_type, name, params, _), body = children
        return ast.Function(return_type, name, params, body, self._sp(meta))

    def prototype(self, meta, children):
        return_type, name, params, span = children[0]
        return ast.Function(return_type, name, params, None, span)

    def params(self, meta, children):
        return list(children)

    def no_params(self, meta, children):
        return []

    def param(self, meta, children):
        *quals, type_name, name, dim = children
        type_name = self._array_type(type_name, dim, meta)
        direction = [q for q in quals if q in ("in", "out", "inout")]
        if len(direction) > 1:
            raise ShaderSyntaxError(f"parameter {name}: one of in, out, inout "
                                    f"(got {' '.join(direction)})", self._sp(meta))
        qualifier = direction[0] if direction else "in"
        if qualifier != "in" and "const" in quals:
            raise ShaderSyntaxError(f"parameter {name}: a const parameter cannot be {qualifier}",
                                    self._sp(meta))
        return ast.Param(type_name, str(name), qualifier, self._sp(meta))

    def param_qualifier(self, meta, children):
        return str(children[0])

    def type_name(self, meta, children):
        token = children[0]
        name = T.TYPE_SPELLINGS.get(str(token), str(token))
        if re.fullmatch(r"mat\dx\d", name):
            raise UnsupportedError(f"non-square matrices ({name}) are not supported: mat2, mat3 "
                                   "and mat4 only", self._tok(token))
        dim = children[1] if len(children) > 1 else None
        return name if dim is None else _ArrayType(name, dim[1], self._sp(meta))

    def array_dim(self, meta, children):
        return ("dim", children[0])

    def _array_type(self, type_name, dim, meta) -> str:
        """A parameter's type: its declared length must be a literal (``float w[3]``)."""
        if isinstance(type_name, _ArrayType):
            if dim is not None:
                raise UnsupportedError("arrays of arrays are not supported", self._sp(meta))
            type_name, dim = type_name.element, ("dim", type_name.length)
        if dim is None:
            return type_name
        length = dim[1]
        if not (isinstance(length, ast.Literal) and length.kind == "int" and length.value > 0):
            raise UnsupportedError("an array parameter's length must be a positive integer "
                                   "literal", length.span if length is not None else
                                   self._sp(meta))
        return T.array_of(type_name, cast(int, length.value))  # (an "int" literal's value)

    def precision_decl(self, meta, children):
        _kw, qual, ty = children
        return ast.Header("precision", (str(qual), ty), self._sp(meta))

    def shader_type(self, meta, children):
        return ast.Header("shader_type", (str(children[1]),), self._sp(meta))

    def render_mode(self, meta, children):
        return ast.Header("render_mode", tuple(str(c) for c in children[1:]), self._sp(meta))

    def group_uniforms(self, meta, children):
        return ast.Header("group_uniforms", tuple(str(c) for c in children[1:]), self._sp(meta))

    def empty_item(self, meta, children):
        return []

    # statements
    def block(self, meta, children):
        body = []
        for child in children:
            body.extend(child if isinstance(child, list) else [child])
        return ast.Block(tuple(body), self._sp(meta))

    def local_decl(self, meta, children):
        inits = [c for c in children if isinstance(c, tuple)]
        *quals, type_name = children[:len(children) - len(inits)]
        storage = self._storage(quals, meta)
        if storage not in ("", "const"):
            raise ShaderSyntaxError(f"'{storage}' declares a global; inside a function only "
                                    "'const' is allowed", self._sp(meta))
        out = []
        for name, dim, hints, init, sp in inits:
            if hints:
                raise UnsupportedError("hints (': ...') are only for uniforms", hints[0].span)
            out.append(_declare(type_name, name, dim, init, storage == "const", sp))
        return out

    def var_init(self, meta, children):
        name, dim, *hints, _equals, init = children
        hints = tuple(h for h in hints if h is not None)
        return (str(name), dim, hints, init, self._sp(meta))

    def hint(self, meta, children):
        name, args = children
        return ast.Hint(str(name), tuple(args or ()), self._sp(meta))

    def assign_expr(self, meta, children):
        target, op, value = children
        if ast.lvalue_parts(target) is None:
            raise ShaderSyntaxError(_NOT_ASSIGNABLE, target.span)
        return ast.AssignExpr(target, str(op), value, span=self._sp(meta))

    def pre_incdec(self, meta, children):
        op, target = children
        return self._incdec(meta, target, op, post=False)

    def post_incdec(self, meta, children):
        target, op = children
        return self._incdec(meta, target, op, post=True)

    def _incdec(self, meta, target, op, post):
        if ast.lvalue_parts(target) is None:
            raise ShaderSyntaxError(_NOT_ASSIGNABLE, target.span)
        one = ast.Literal(1, "int", span=self._sp(meta))
        return ast.AssignExpr(target, "+=" if op == "++" else "-=", one, span=self._sp(meta),
                              post=post)

    def for_step(self, meta, children):
        steps = [_assignment(x, x.span) if isinstance(x, ast.AssignExpr) else
                 ast.ExprStmt(x, x.span) for x in children]
        return steps[0] if len(steps) == 1 else ast.Block(tuple(steps), self._sp(meta))

    def expr_stmt(self, meta, children):
        e = children[0]
        if isinstance(e, ast.AssignExpr):  # x = ...; is an assignment statement
            return _assignment(e, self._sp(meta))
        return ast.ExprStmt(e, self._sp(meta))

    def if_stmt(self, meta, children):
        cond, then, otherwise = children
        return ast.If(cond, _as_stmt(then), _as_stmt(otherwise), self._sp(meta))

    def for_stmt(self, meta, children):
        init, cond, step, body = children
        init = (_assignment(init, init.span) if isinstance(init, ast.AssignExpr) else
                ast.ExprStmt(init, init.span) if isinstance(init, ast.Expr) else init)
        # (init and step None where the source leaves them out: _as_stmt(None) is None)
        return ast.For(_as_stmt(init), cond, _as_stmt(step), _as_stmt(body), self._sp(meta))

    def while_stmt(self, meta, children):
        cond, body = children
        return ast.While(cond, _as_stmt(body), False, self._sp(meta))

    def do_stmt(self, meta, children):
        body, cond = children
        return ast.While(cond, _as_stmt(body), True, self._sp(meta))

    def return_stmt(self, meta, children):
        return ast.Return(children[0], self._sp(meta))

    def break_stmt(self, meta, children):
        return ast.Break(self._sp(meta))

    def continue_stmt(self, meta, children):
        return ast.Continue(self._sp(meta))

    def case_label(self, meta, children):
        return ("case", children[0])

    def default_label(self, meta, children):
        return ("default", None)

    def switch_clause(self, meta, children):
        labels = tuple(c for c in children if isinstance(c, tuple))
        body = []
        for c in children:
            if not isinstance(c, tuple):
                body.extend(c if isinstance(c, list) else [c])
        return ast.SwitchClause(labels, tuple(body), self._sp(meta))

    def switch_stmt(self, meta, children):
        selector, *clauses = children
        defaults = [c.span for c in clauses for kind, _ in c.labels if kind == "default"]
        if len(defaults) > 1:
            raise ShaderSyntaxError("a switch has at most one default label", defaults[1])
        return ast.Switch(selector, tuple(clauses), self._sp(meta))

    def empty_stmt(self, meta, children):
        return ast.Block((), self._sp(meta))

    # expressions
    def conditional(self, meta, children):
        cond, then, otherwise = children
        return ast.Conditional(cond, then, otherwise, span=self._sp(meta))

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

    def index(self, meta, children):
        base, index = children
        return ast.Index(base, index, span=self._sp(meta))

    def construct(self, meta, children):
        type_name, args = children
        name = self.type_name(meta, [type_name])
        return ast.Construct(name, tuple(args or ()), span=self._sp(meta))

    def array_construct(self, meta, children):
        """``float[3](a, b, c)`` or ``float[](a, b, c)``: the type ``float[3]``."""
        type_name, (_, length), args = children
        args = tuple(args or ())
        name = self.type_name(meta, [type_name])
        if length is not None and not (isinstance(length, ast.Literal) and length.kind == "int"):
            raise UnsupportedError("an array constructor's length must be an integer literal "
                                   "(or left out: float[](...))", length.span)
        if length is not None and length.value != len(args):
            raise ShaderSyntaxError(f"{name}[{length.value}] is given {len(args)} elements",
                                    self._sp(meta))
        if not args:
            raise ShaderSyntaxError("an array needs at least one element", self._sp(meta))
        return ast.Construct(T.array_of(name, len(args)), args, span=self._sp(meta))

    def args(self, meta, children):
        return list(children)

    def var(self, meta, children):
        return ast.Var(str(children[0]), span=self._sp(meta))

    def float_lit(self, meta, children):
        text = str(children[0]).rstrip("fF")
        return ast.Literal(float(text), "float", span=self._sp(meta))

    def int_lit(self, meta, children):
        token = children[0]
        unsigned = str(token)[-1] in "uU"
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
        if unsigned:
            if value > 2**32 - 1:
                raise UnsupportedError(f"integer literal {text}u does not fit in a 32-bit uint",
                                       self._tok(token))
            return ast.Literal(value, "uint", span=self._sp(meta))
        if value > 2**31 - 1:
            # GLSL takes a decimal literal past INT_MAX as an error, a hexadecimal one as its
            # bits (0xFFFFFFFF is -1)
            if not hexadecimal or value > 2**32 - 1:
                raise UnsupportedError(f"integer literal {text} does not fit in a 32-bit int",
                                       self._tok(token))
            value -= 2**32
        return ast.Literal(value, "int", span=self._sp(meta))

    def bool_lit(self, meta, children):
        return ast.Literal(str(children[0]) == "true", "bool", span=self._sp(meta))


_NOT_ASSIGNABLE = "only a variable, or an element, member or swizzle of one, can be assigned to"


def _assignment(e: ast.AssignExpr, span: Span) -> ast.Assign:
    """The statement ``target op value``: the target a variable, its indices, members and
    swizzle (the path; the type checker tells members from swizzles)."""
    parts = ast.lvalue_parts(e.target)
    if parts is None:
        raise ShaderSyntaxError(_NOT_ASSIGNABLE, e.target.span)
    name, path, fields = parts
    return ast.Assign(name, "", e.op, e.value, span, path + ((fields,) if fields else ()))


@dataclass(frozen=True)
class _ArrayType:
    """``elem[length]`` written in a type (``float[3] a``), before the declaration's name."""

    element: str
    length: object  # an ast.Expr, or None for []
    span: Span


def _declare(type_name, name, dim, init, const, span) -> ast.Declare:
    """A declaration; an array's length, wherever it was written (``float[3] a`` or
    ``float a[3]``), is read here when a literal, else left to the type checker."""
    if isinstance(type_name, _ArrayType):
        if dim is not None:
            raise UnsupportedError("arrays of arrays are not supported", span)
        type_name, dim = type_name.element, ("dim", type_name.length)
    if dim is None:
        return ast.Declare(type_name, name, init, const, span)
    length = dim[1]
    if isinstance(length, ast.Literal) and length.kind == "int":
        if length.value <= 0:
            raise ShaderSyntaxError(f"array {name!r} must have a positive length", length.span)
        value = cast(int, length.value)  # (an "int" literal's value)
        return ast.Declare(T.array_of(type_name, value), name, init, const, span)
    return ast.Declare(type_name + "[]", name, init, const, span, length)


def _token_span(pre: Preprocessed, token) -> Span:
    return pre.span(token.line, token.column, token.end_line, token.end_column)


def _as_stmt(item):
    """A declaration list in statement position (``if (c) float x;``) becomes a block."""
    if isinstance(item, list):
        return ast.Block(tuple(item), item[0].span if item else ast.NO_SPAN)
    return item


def _check_words(tokens, pre: Preprocessed):
    for token in tokens:
        if token.type == "NAME" and str(token) in UNSUPPORTED_WORDS:
            raise UnsupportedError(UNSUPPORTED_WORDS[str(token)], _token_span(pre, token))
        yield token


def _syntax_error(exc: lark.exceptions.LarkError, pre: Preprocessed) -> ShaderError:
    text = pre.text
    if isinstance(exc, lark.exceptions.UnexpectedCharacters):
        span = pre.span(exc.line, exc.column, exc.line, exc.column + 1)
        pos = cast(int, exc.pos_in_stream)  # (lark sets it to the lexer's position here)
        char = text[pos] if 0 <= pos < len(text) else "?"
        if char in UNEXPECTED_CHARS:
            return UnsupportedError(UNEXPECTED_CHARS[char], span)
        return ShaderSyntaxError(f"unexpected character {char!r}", span)
    if isinstance(exc, lark.exceptions.UnexpectedToken):
        token = exc.token
        if token.type == "$END":
            main = pre.main
            lines = main.text.rstrip().split("\n")  # point after the last real text
            line = len(lines)
            col = len(lines[-1]) + 1
            span = main.span(line, max(col - 1, 1), line, col)
            return ShaderSyntaxError("unexpected end of file (missing '}' or ';'?)", span)
        span = _token_span(pre, token)
        if span.source_line()[span.column - 1:].startswith("/*") or span.source_line()[
                max(span.column - 2, 0):].startswith("/*"):
            return ShaderSyntaxError("unterminated /* block comment", span)
        expected = sorted({TOKEN_NAMES.get(e, f"'{e.lower()}'") for e in exc.expected})
        hint = ", ".join(expected[:6]) + (", ..." if len(expected) > 6 else "")
        return ShaderSyntaxError(f"unexpected {str(token)!r}; expected {hint}", span)
    return ShaderSyntaxError(str(exc).splitlines()[0])


@deep_stack
def parse_preprocessed(pre: Preprocessed) -> ast.Program:
    """Parse what the preprocessor made; raises :class:`ShaderError` subclasses only."""
    return _parse(pre)


def _parse(pre: Preprocessed) -> ast.Program:
    parser = _lark()
    try:
        # Lex once up front so unsupported words are reported at their own
        # position rather than as a confusing error at the next token.
        names = _STRUCT_NAMES.set(frozenset(_STRUCT_RE.findall(pre.text)))
        try:
            for _ in _check_words(parser.lex(pre.text), pre):
                pass
            tree = parser.parse(pre.text)
        finally:
            _STRUCT_NAMES.reset(names)
    except ShaderError:
        raise
    except RecursionError:
        raise too_deep(pre.main.name, pre.main.text) from None
    except lark.exceptions.LarkError as exc:
        raise _syntax_error(exc, pre) from None
    _check_depth(tree, pre)
    try:
        program = _Build(pre).transform(tree)
    except lark.exceptions.VisitError as exc:
        if isinstance(exc.orig_exc, ShaderError):
            raise exc.orig_exc from None
        if isinstance(exc.orig_exc, RecursionError):
            raise too_deep(pre.main.name, pre.main.text) from None
        raise
    except RecursionError:
        raise too_deep(pre.main.name, pre.main.text) from None
    return _flatten_items(program)


def _check_depth(tree: lark.Tree, pre: Preprocessed) -> None:
    """Refuses a parse tree deeper than MAX_SYNTAX_DEPTH, located at its deepest point (found
    without recursion: this is what keeps the recursive passes after it within their stack)."""
    deepest, at = 0, tree
    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > deepest:
            deepest, at = depth, node
        stack.extend((c, depth + 1) for c in node.children if isinstance(c, lark.Tree))
    if deepest <= MAX_SYNTAX_DEPTH:
        return
    meta = at.meta
    span = (pre.span(meta.line, meta.column, meta.end_line, meta.end_column)
            if not getattr(meta, "empty", True) else None)
    raise UnsupportedError(f"the shader nests {deepest} levels deep here, deeper than clbl "
                           f"takes ({MAX_SYNTAX_DEPTH} levels of nested calls, operators in one "
                           "chain or if-else branches): split it into statements", span)


def parse(source: str, filename: str = "<string>",
          options: PreprocessOptions = PreprocessOptions()) -> ast.Program:
    """Preprocess and parse shader source text; raises :class:`ShaderError` subclasses only."""
    return parse_preprocessed(preprocess(from_text(source, filename), options))


def parse_file(path: str | Path, options: PreprocessOptions = PreprocessOptions()) -> ast.Program:
    """Read, preprocess and parse a shader file (its directory is searched for includes)."""
    return parse_preprocessed(preprocess(read_source(path), options, path))


def _flatten_items(program: ast.Program) -> ast.Program:
    items: list[ast.Node] = []
    for item in program.items:
        items.extend(item if isinstance(item, list) else [item])
    return program.replace(items=tuple(items))
