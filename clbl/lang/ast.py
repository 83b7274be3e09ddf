"""Immutable AST nodes of the shader language, with source spans.

Nodes are frozen dataclasses with children as tuples.  Equality and hashing
ignore spans (two ``x + 1.0`` at different places are equal) but include
literal types (``1`` is not ``1.0``).  Hashes are cached so that large shared
trees hash in time linear in their number of distinct nodes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar, cast, dataclass_transform

from clbl.source.errors import Span

NO_SPAN = Span("<generated>", 0, 0, 0, 0)


def _cached_hash(self) -> int:
    try:
        return self.__dict__["_hash"]
    except KeyError:
        pass
    # the unhashed nodes below first, children before parents, without recursion: the IR of
    # a 256-step ray march is a chain of thousands of nodes, each hashed from its children's
    stack = [(self, False)]
    while stack:
        n, ready = stack.pop()
        if "_hash" in n.__dict__:
            continue
        values = [getattr(n, name) for name in n._compared]
        if not ready:
            stack.append((n, True))
            parts = list(values)
            while parts:
                v = parts.pop()
                if isinstance(v, tuple):
                    parts.extend(v)
                elif type(v).__hash__ is _cached_hash and "_hash" not in v.__dict__:
                    stack.append((v, False))
            continue
        object.__setattr__(n, "_hash", hash((type(n).__name__,) + tuple(values)))
    return self.__dict__["_hash"]


_EQUAL: set[tuple[int, int]] | None = None  # pairs proven equal during the outermost comparison


def _structural_eq(self, other) -> bool:
    """Equality by structure: cached hashes first (unequal trees differ at once), then the
    fields, with pairs already proven equal remembered, so comparing two equal but distinct
    DAGs is linear in their size (dataclass equality re-walked every path: exponential)."""
    global _EQUAL
    if self is other:
        return True
    if type(self) is not type(other) or hash(self) != hash(other):
        return False
    outer = _EQUAL is None
    if _EQUAL is None:
        _EQUAL = set()
    equal = _EQUAL  # the set the nested comparisons share
    try:
        key = (id(self), id(other))
        if key in equal:
            return True
        same = all(getattr(self, n) == getattr(other, n) for n in self._compared)
        if same:
            equal.add(key)
        return same
    finally:
        if outer:
            _EQUAL = None


_N = TypeVar("_N")


@dataclass_transform(frozen_default=True, eq_default=False, field_specifiers=(field,))
def node(cls: type[_N]) -> type[_N]:
    """Decorator: a frozen dataclass node with a cached structural hash and equality."""
    cls = dataclass(frozen=True, eq=False)(cls)
    # the fields equality and the hash compare, once per class (dataclasses.fields() at each
    # node hashed was a tenth of a search's time)
    setattr(cls, "_compared", tuple(f.name for f in dataclasses.fields(cast(Any, cls))
                                    if f.compare))
    # (setattr: mypy forbids assigning a method on a class, which is the point here)
    setattr(cls, "__hash__", _cached_hash)
    setattr(cls, "__eq__", _structural_eq)
    return cls


def span_field() -> Span:
    return field(default=NO_SPAN, compare=False, repr=False)


class Node:
    """Base of every source AST node."""

    span: Span
    __dataclass_fields__: ClassVar[dict[str, Any]]  # every node type is a dataclass (@node)

    def replace(self, **changes):
        return dataclasses.replace(self, **changes)


def referenced(root: Node) -> set[str]:
    """The names every :class:`Var` below ``root`` reads and every :class:`Assign` writes
    (shadowing aside: a superset)."""
    out, stack = set(), [root]
    while stack:
        n = stack.pop()
        if isinstance(n, (Var, Assign)):
            out.add(n.name)
        if isinstance(n, Node):
            stack.extend(getattr(n, f.name) for f in dataclasses.fields(n) if f.name != "span")
        elif isinstance(n, (tuple, list)):
            stack.extend(n)
    return out


# --- expressions --------------------------------------------------------------

class Expr(Node):
    """An expression.  ``ty`` is filled in by the type checker (None before)."""

    ty: str | None


@node
class Literal(Expr):
    value: float | int | bool
    kind: str  # "float" | "int" | "bool": part of identity, so 1 != 1.0
    ty: str | None = None
    span: Span = span_field()


@node
class Var(Expr):
    name: str
    ty: str | None = None
    span: Span = span_field()


@node
class Unary(Expr):
    op: str  # "-", "+", "!"
    operand: Expr
    ty: str | None = None
    span: Span = span_field()


@node
class Binary(Expr):
    op: str  # + - * / % < <= > >= == != && ||
    left: Expr
    right: Expr
    ty: str | None = None
    span: Span = span_field()
    site: int | None = None  # candidate-node id: a square x*x or a float comparison


@node
class Conditional(Expr):
    cond: Expr
    then: Expr
    otherwise: Expr
    ty: str | None = None
    span: Span = span_field()


@node
class Call(Expr):
    """A call of a builtin or of a helper function."""

    name: str
    args: tuple[Expr, ...]
    ty: str | None = None
    span: Span = span_field()
    site: int | None = None  # candidate-node id when band-limitable


@node
class Construct(Expr):
    """A type constructor ``vec3(...)``, ``float(i)``; conversions are these too."""

    type_name: str
    args: tuple[Expr, ...]
    ty: str | None = None
    span: Span = span_field()


@node
class Swizzle(Expr):
    base: Expr
    fields: str  # as written: "xy", "rgb", "st"
    ty: str | None = None
    span: Span = span_field()


@node
class AssignExpr(Expr):
    """An assignment inside an expression (``(f.xy = iResolution.xy)``): its value is the
    target's after the write.  Parsed: ``target``, ``op``, ``value``; type-checked: ``stmt``,
    the write as an :class:`Assign`, and ``read``, the target read back (``x++``, ``post``: the
    value before the write)."""

    target: Expr
    op: str
    value: Expr
    ty: str | None = None
    span: Span = span_field()
    stmt: object = None
    read: Expr | None = None
    post: bool = False


@node
class Index(Expr):
    """``base[index]``: a vector's component, a matrix's column, an array's element."""

    base: Expr
    index: Expr
    ty: str | None = None
    span: Span = span_field()


# --- statements ---------------------------------------------------------------

class Stmt(Node):
    """A statement."""


@node
class Declare(Stmt):
    """``type_name name = init``.  An array whose length the parser could not read
    (``float a[N]``, ``vec2 p[] = ...``) has ``type_name`` ``elem[]`` and its length
    expression in ``length`` (None: the initializer's); the type checker sets both."""

    type_name: str
    name: str
    init: Expr | None
    const: bool = False
    span: Span = span_field()
    length: Expr | None = None


@node
class Assign(Stmt):
    """``target op value``; ``op`` is = or a compound assignment; the target is ``name``, then
    each of ``path`` in turn (an index expression ``[i]`` or a struct member's name ``.pos``),
    then swizzled by ``fields`` (or ''; the parser leaves every ``.x`` in ``path``, the type
    checker moves a vector's swizzle to ``fields``)."""

    name: str
    fields: str
    op: str
    value: Expr
    span: Span = span_field()
    path: tuple = ()


@node
class ExprStmt(Stmt):
    expr: Expr
    span: Span = span_field()


@node
class If(Stmt):
    cond: Expr
    then: Stmt
    otherwise: Stmt | None
    span: Span = span_field()


@node
class For(Stmt):  # init, cond and step None where the source leaves them out
    init: Stmt
    cond: Expr
    step: Stmt
    body: Stmt
    span: Span = span_field()
    # The counter's value on each iteration, filled in by the type checker.
    counter_values: tuple = field(default=(), compare=False, repr=False)


@node
class Return(Stmt):
    value: Expr | None
    span: Span = span_field()


@node
class While(Stmt):
    """``while (cond) body``, or ``do body while (cond);`` (``do``: the body runs once first).
    It unrolls until its condition is false for every pixel (clbl.ir.elaborate).  ``step``: a
    for loop's step, run after the body even where it continued."""

    cond: Expr
    body: Stmt
    do: bool = False
    span: Span = span_field()
    step: Stmt | None = None


@node
class Break(Stmt):
    """``break``: the innermost loop ends for the pixels that reach it."""

    span: Span = span_field()


@node
class Continue(Stmt):
    """``continue``: the innermost loop's current iteration ends for the pixels that reach it."""

    span: Span = span_field()


@node
class SwitchClause(Node):
    """``case 1: case 2: default: body``: ``labels`` are ("case", expr) or ("default", None)."""

    labels: tuple
    body: tuple[Stmt, ...]
    span: Span = span_field()


@node
class Switch(Stmt):
    """``switch (selector) { clauses }``; the type checker lowers it (clbl.lang.typecheck)."""

    selector: Expr
    clauses: tuple[SwitchClause, ...]
    span: Span = span_field()


@node
class Block(Stmt):
    body: tuple[Stmt, ...]
    span: Span = span_field()


# --- top level ----------------------------------------------------------------

@node
class Param(Node):
    type_name: str
    name: str
    qualifier: str = "in"  # "in", "out" or "inout"
    span: Span = span_field()

    @property
    def writes(self) -> bool:
        """The callee's value is copied back to the caller's argument."""
        return self.qualifier != "in"


@node
class Function(Node):
    return_type: str  # a value type, or "void"
    name: str
    params: tuple[Param, ...]
    body: Block | None  # None: a prototype (a declaration without a body)
    span: Span = span_field()


@node
class Hint(Node):
    """A Godot uniform hint: ``source_color``, ``hint_range(0.0, 1.0, 0.01)``."""

    name: str
    args: tuple[Expr, ...] = ()
    span: Span = span_field()


#: storage of a global: const, uniform, in/varying (a fragment shader's inputs), out (its
#: outputs), or "" (a plain variable the shader's functions may change)
STORAGES = ("const", "uniform", "in", "out", "")


@node
class StructDef(Node):
    """``struct name { type field; ... };``: its fields' (type name, name), in order."""

    name: str
    fields: tuple[tuple[str, str], ...]
    span: Span = span_field()


@node
class Member(Expr):
    """``base.name`` of a struct (the type checker tells it from a swizzle)."""

    base: Expr
    name: str
    ty: str | None = None
    span: Span = span_field()


@node
class GlobalVar(Node):
    decl: Declare
    storage: str
    hints: tuple[Hint, ...] = ()
    span: Span = span_field()


@node
class Header(Node):
    """A statement outside functions that declares nothing: ``precision highp float;``,
    Godot's ``shader_type spatial;``, ``render_mode unshaded, cull_disabled;`` and
    ``group_uniforms``.  ``words`` after the keyword, as written."""

    kind: str  # "precision", "shader_type", "render_mode", "group_uniforms"
    words: tuple[str, ...]
    span: Span = span_field()


@node
class Program(Node):
    items: tuple[Node, ...]
    filename: str = "<string>"
    source: str = field(default="", compare=False, repr=False)
    span: Span = span_field()
    # what the preprocessor read (clbl.source.Preprocessed: #version, #extension, includes)
    preprocessed: object = field(default=None, compare=False, repr=False)

    @property
    def functions(self) -> dict[str, Function]:
        """Functions with a body, by name (of an overloaded name, the first definition)."""
        out: dict[str, Function] = {}
        for f in self.items:
            if isinstance(f, Function) and f.body is not None:
                out.setdefault(f.name, f)
        return out

    def definitions(self, name: str) -> list[Function]:
        """Every definition (with a body) of ``name``, in source order (overloads)."""
        return [f for f in self.items if isinstance(f, Function) and f.body is not None
                and f.name == name]

    def entry_function(self, name: str) -> Function | None:
        """The definition an entry ``name`` means: of an overloaded name (lygia's random(float),
        random(vec2), random(vec3)), the one of a vec2 coordinate, else of a vec3, else the
        first."""
        defs = self.definitions(name)
        for ty in ("vec2", "vec3"):
            for f in defs:
                if any(not p.writes and p.type_name == ty for p in f.params):
                    return f
        return defs[0] if defs else None

    @property
    def globals(self) -> tuple[GlobalVar, ...]:
        return tuple(g for g in self.items if isinstance(g, GlobalVar))

    @property
    def constants(self) -> tuple[Declare, ...]:
        return tuple(g.decl for g in self.globals if g.storage == "const")

    def headers(self, kind: str) -> tuple[Header, ...]:
        return tuple(h for h in self.items if isinstance(h, Header) and h.kind == kind)


def lvalue_parts(e: Expr) -> tuple[str, tuple, str] | None:
    """What an expression names when written to (an out argument): the variable, its indices
    and members (a str) in order, its final swizzle; None for a value that is no variable's
    part."""
    fields = ""
    if isinstance(e, Swizzle):
        fields = e.fields
        e = e.base
    path = []
    while isinstance(e, (Index, Member, Swizzle)):  # (an untyped member is a Swizzle)
        path.append(e.index if isinstance(e, Index) else e.name if isinstance(e, Member)
                    else e.fields)
        e = e.base
    if not isinstance(e, Var):
        return None
    return e.name, tuple(reversed(path)), fields


def written_arguments(args, params):
    """(parameter name, variable, indices and members, final swizzle) of each argument a call
    writes back (its parameter ``out`` or ``inout``), left to right: what both evaluators copy
    back after the call."""
    for a, p in zip(args, params):
        if p.writes:
            target = lvalue_parts(a)
            if target is None:  # (the type checker rejects it)
                raise AssertionError("an out argument that is no variable")
            yield (p.name, *target)
