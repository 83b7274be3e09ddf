"""Type checking: resolves names, fills in every expression's type, inserts
implicit int→float conversions, and rejects what clbl cannot compile.

The result, :class:`CheckedShader`, is what every later pass consumes: the
typed AST, the entry function and its scene inputs, the output type, the globals
(constants, uniforms, inputs, outputs and plain variables), and the band-limiting
candidate *sites* (call sites of candidate builtins and squares ``x*x``) numbered in
source order.

A shader's convention (clbl.lang.conventions) adds *provided* items: the globals it
declares (``gl_FragCoord``, ``iTime``, Godot's ``UV``) and the entry wrapper that calls the
author's entry.  Provided code may use GLSL's reserved names and set inputs; the author's
code may read them and write only what GLSL lets a fragment shader write.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import cast

import numpy as np

from clbl import builtins as bi
from clbl.lang import ast
from clbl.lang import types as T
from clbl.source.files import deep_stack, too_deep
from clbl.source.errors import (ShaderError, ShaderNameError, ShaderTypeError, ShaderWarning, Span,
                                UnsupportedError)
from clbl.lang.conventions import provider_note
from clbl.lang.loops import NotCounted, const_scalar, unroll_values
from clbl.lang.signatures import convert, match_builtin
from clbl.scene.inputs import ENTRY_TYPES

# Scene inputs an entry function may take, by name (clbl.scene.inputs declares them).
SCENE_INPUTS = ENTRY_TYPES
OUTPUT_TYPES = ("float", "vec3", "vec4")  # vec4: RGB and an alpha clbl passes through
VALUE_TYPES = ("float", "int", "bool", "vec2", "vec3", "vec4")
TEXTURES = ("texture", "texture2D", "textureLod", "texelFetch", "texture2DLod", "textureGrad",
            "textureProj", "textureSize", "textureOffset", "texture2DProj", "textureCube")
ARITH = {"+", "-", "*", "/"}
TEXTURE_ADVICE = ("textures are not supported: clbl band-limits procedural patterns, which "
                  "compute their colour from coordinates alone; replace the texture read by the "
                  "pattern that made the texture, or by a uniform colour")
MAX_UNROLLED = 65536  # total iterations of nested loops (each loop: loops.MAX_ITERATIONS)
COMPARE = {"<", "<=", ">", ">="}
# the screen-space derivatives: the footprint's Jacobian through the program (clbl.bandlimit.screen)
SCREEN_DERIVATIVES = ("dFdx", "dFdy", "fwidth")


@dataclass(frozen=True)
class Site:
    """A candidate node for band-limiting: a builtin call or a square."""

    id: int
    builtin: str  # builtin name, "sq" for x*x, "cmp" for a float comparison, "piecewise"
    span: Span
    covers: tuple[int, ...] = ()  # a piecewise subprogram: the source sites inside it


@dataclass(frozen=True)
class Global:
    """A checked global: ``storage`` as in :data:`clbl.lang.ast.STORAGES`, ``init`` its typed
    initializer (a constant expression for const and uniform), ``provided`` when the
    convention declares it."""

    name: str
    ty: str
    storage: str
    init: ast.Expr | None
    span: Span
    hints: tuple[ast.Hint, ...] = ()
    provided: bool = False


@dataclass(frozen=True)
class CheckedShader:
    program: ast.Program
    functions: dict[str, ast.Function]
    constants: tuple[ast.Declare, ...]
    entry: ast.Function
    inputs: tuple[str, ...]
    output: str
    sites: dict[int, Site] = field(default_factory=dict)
    # every global but the constants, in declaration order (provided ones first)
    variables: tuple[Global, ...] = ()
    # uniform name -> what it reads: ("input", scene input) or ("value", components);
    # set by the convention (clbl.lang.conventions.bind) once the uniforms' values are known
    bindings: dict = field(default_factory=dict)
    warnings: tuple = ()  # ShaderWarning: what runs, but likely not as meant

    @property
    def filename(self) -> str:
        return self.program.filename

    @property
    def uniforms(self) -> tuple[Global, ...]:
        return tuple(g for g in self.variables if g.storage == "uniform")


@dataclass
class _Symbol:
    ty: str
    const: bool
    counter: bool = False
    init: ast.Expr | None = None  # a const's typed initializer
    storage: str = "local"  # "local", "param", or a global's storage
    provided: bool = False


class _Scope:
    def __init__(self, parent: "_Scope | None" = None):
        self.parent = parent
        self.names: dict[str, _Symbol] = {}

    def lookup(self, name: str) -> _Symbol | None:
        scope: _Scope | None = self
        while scope is not None:
            if name in scope.names:
                return scope.names[name]
            scope = scope.parent
        return None


def _check_identifier(name: str, span: Span, provided: bool = False, function: bool = False):
    """A name the author declares; a variable may hide a builtin function (GLSL lets a
    parameter be called ``radians``), a function may not redefine one."""
    if not provided and (name.startswith("gl_") or "__" in name):
        raise ShaderNameError(f"identifier {name!r} is reserved (names may not start with 'gl_' "
                              "or contain '__')", span)
    if not provided and name.startswith("clbl_"):
        raise ShaderNameError(f"identifier {name!r} is reserved (names starting 'clbl_' are "
                              "clbl's own)", span)
    if function and bi.lookup(name) is not None:
        raise ShaderNameError(f"{name!r} is a builtin function and cannot be redefined", span)


class TypeChecker:
    """Walks the AST once, returning typed copies of every node.  ``provided``: the items
    of ``program`` its convention added (by identity), see the module's docs."""

    def __init__(self, program: ast.Program, entry: str = "shade",
                 provided: frozenset[int] = frozenset()):
        self.program, self.entry_name = program, entry
        self.provided = provided
        self.functions: dict[str, ast.Function] = {}
        self.signatures: dict[str, ast.Function] = {}  # by internal name (see overloads)
        # source name -> its definitions and prototypes, in source order; an overloaded
        # function's definitions are named name__type_type internally ('__' is never a user's)
        self.overloads: dict[str, list[ast.Function]] = {}
        self.sites: dict[int, Site] = {}
        self.call_stack: list[str] = []
        self.globals = _Scope()
        self.variables: list[Global] = []
        self.return_type = "float"
        self.privileged = False  # checking a provided function
        self.unrolled = 1  # product of the trip counts of the enclosing loops
        self.loop_depth = 0  # loops around the statement being checked, in this function
        self.effects: dict[str, bool] = {}  # function -> writes globals or out parameters
        self.pure: dict[int, ast.Expr] = {}  # id -> expression without effects (no_effects)
        self.constant_memo: dict[int, tuple[ast.Expr, bool]] = {}  # (constant)
        self.warnings: list[ShaderWarning] = []

    # --- top level ---------------------------------------------------------
    def check(self) -> CheckedShader:
        for item in self.program.items:
            if isinstance(item, ast.Function):
                _check_identifier(item.name, item.span, id(item) in self.provided, function=True)
                self.overload(item)
        for name, fns in self.overloads.items():
            defined = [f for f in fns if f.body is not None]
            for f in defined:
                internal = name if len(defined) == 1 else _mangled(f)
                self.signatures[internal] = f.replace(name=internal)
                if id(f) in self.provided:
                    self.provided = self.provided | {id(self.signatures[internal])}
        constants = []
        user_names = {g.decl.name: g for g in self.program.globals if id(g) not in self.provided}
        for item in self.program.items:
            if isinstance(item, ast.GlobalVar):
                mine = id(item) in self.provided
                if mine and item.decl.name in user_names:
                    self.redeclared(item, user_names[item.decl.name])
                    continue
                decl = self.global_var(item, mine)
                if item.storage == "const":
                    constants.append(decl)
        entry = self.signatures.get(self.entry_name)
        if entry is None:
            if self.entry_name in self.overloads:
                raise ShaderNameError(f"the entry {self.entry_name!r} is overloaded: clbl needs "
                                      "one", self.overloads[self.entry_name][1].span)
            names = ", ".join(self.overloads) or "none"
            raise ShaderNameError(f"no entry function {self.entry_name!r} (functions: {names})",
                                  Span(self.program.filename, 1, 1, 1, 2, self.program.source))
        inputs = self.entry_inputs(entry)
        typed_entry = self.function(entry)
        for fn in self.signatures.values():  # unused helpers are checked too
            self.function(fn)
        return CheckedShader(self.program, dict(self.functions), tuple(constants), typed_entry,
                             inputs, entry.return_type, dict(sorted(self.sites.items())),
                             tuple(self.variables), warnings=tuple(self.warnings))

    def overload(self, fn: ast.Function):
        """Add a definition or prototype of ``fn.name``: one definition per parameter list
        (GLSL overloads by parameter types, not by return type or qualifiers)."""
        same = [f for f in self.overloads.setdefault(fn.name, [])
                if [p.type_name for p in f.params] == [p.type_name for p in fn.params]]
        for other in same:
            if (other.return_type, [p.qualifier for p in other.params]) != (
                    fn.return_type, [p.qualifier for p in fn.params]):
                raise ShaderTypeError(f"{fn.name}() is declared with the parameters of another "
                                      "declaration but another return type or qualifiers",
                                      fn.span)
            if other.body is not None and fn.body is not None:
                raise ShaderNameError(f"function {fn.name}({_param_types(fn)}) is defined twice",
                                      fn.span)
        if fn.body is not None:
            self.overloads[fn.name] = [f for f in self.overloads[fn.name] if f not in same]
        if fn.body is not None or not same:
            self.overloads[fn.name].append(fn)

    def resolve(self, e: ast.Call, args) -> ast.Function:
        """The definition of ``e.name`` a call with typed ``args`` calls: the one taking their
        types exactly, else the one they convert to (int to float), else an error."""
        fns = [f for f in self.overloads[e.name] if len(f.params) == len(args)]
        exact = [f for f in fns if all(a.ty == p.type_name for a, p in zip(args, f.params))]
        loose = [f for f in fns if all(a.ty == p.type_name or (
            a.ty == "int" and p.type_name == "float" and not p.writes)
            for a, p in zip(args, f.params))]
        chosen = exact or loose
        if len(self.overloads[e.name]) == 1 and fns:
            chosen = fns  # not overloaded: each argument's own error is the clearer one
        if len(chosen) == 1:
            fn = chosen[0]
            if fn.body is None:
                raise ShaderNameError(f"{e.name}() is declared but never defined", e.span)
            internal = e.name if self.signatures.get(e.name) is not None else _mangled(fn)
            return self.signatures[internal]
        forms = " or ".join(f"{e.name}({_param_types(f)})" for f in self.overloads[e.name])
        given = ", ".join(a.ty for a in args)
        if not chosen and len(self.overloads[e.name]) == 1 and len(fns) == 0:
            raise ShaderTypeError(f"{e.name}() takes {len(self.overloads[e.name][0].params)} "
                                  f"arguments, got {len(args)}", e.span)
        what = "no form of" if not chosen else "more than one form of"
        raise ShaderTypeError(f"{what} {e.name}() takes ({given}); it is {forms}", e.span)

    def redeclared(self, provided: ast.GlobalVar, user: ast.GlobalVar):
        """The author declares a name the convention provides (``uniform float iTime;`` in a
        Shadertoy shader): the same uniform is the same uniform, anything else a clash."""
        if provided.storage == user.storage == "uniform" and \
                provided.decl.type_name == user.decl.type_name:
            return
        raise ShaderNameError(f"{user.decl.name!r} is provided by the shader's convention as "
                              f"{provided.storage} {provided.decl.type_name}", user.span)

    def entry_inputs(self, fn: ast.Function) -> tuple[str, ...]:
        if fn.return_type not in OUTPUT_TYPES:
            raise ShaderTypeError(f"entry function {fn.name!r} must return float (grey) or vec3 "
                                  f"(RGB), not {fn.return_type}", fn.span)
        for p in fn.params:
            want = SCENE_INPUTS.get(p.name)
            if T.is_sampler(p.type_name):
                raise UnsupportedError(f"parameter {p.name!r}: {TEXTURE_ADVICE}", p.span)
            if want is None:
                known = ", ".join(f"{t} {n}" for n, t in SCENE_INPUTS.items())
                raise ShaderNameError(f"entry parameter {p.name!r} is not a scene input "
                                      f"(known: {known})", p.span)
            if p.type_name != want or p.writes:
                raise ShaderTypeError(f"scene input {p.name!r} has type {want}, not "
                                      f"{'' if not p.writes else p.qualifier + ' '}{p.type_name}",
                                      p.span)
        return tuple(p.name for p in fn.params)

    def global_var(self, g: ast.GlobalVar, provided: bool) -> ast.Declare:
        decl = g.decl
        _check_identifier(decl.name, decl.span, provided)
        if decl.name in self.globals.names or decl.name in self.overloads:
            raise ShaderNameError(f"{decl.name!r} is already defined", decl.span)
        if decl.type_name == "void":
            raise ShaderTypeError("variables cannot be void", decl.span)
        if T.is_sampler(decl.type_name) and g.storage != "uniform":
            raise ShaderTypeError(f"a {decl.type_name} can only be a uniform", decl.span)
        decl = self.array_length(decl, self.globals)
        if T.is_aggregate(decl.type_name) and g.storage in ("uniform", "in", "out"):
            raise UnsupportedError(f"{g.storage} {T.display(decl.type_name)} {decl.name!r}: a "
                                   "uniform, input "
                                   "or output must be a scalar or a vector (declare the matrix "
                                   "or array inside the shader, from scalar or vector uniforms)",
                                   decl.span)
        init = None
        if decl.init is not None:
            if g.storage in ("in", "out"):
                raise ShaderTypeError(f"an {g.storage} variable cannot have an initializer",
                                      decl.span)
            if T.is_sampler(decl.type_name):
                raise ShaderTypeError("a sampler cannot have an initializer", decl.span)
            init = self.assignable(self.expr(decl.init, self.globals), decl.type_name, decl.span)
            if g.storage in ("const", "uniform"):
                self.require_constant(init, self.globals)
        elif g.storage == "const":
            raise ShaderTypeError(f"const {decl.name!r} needs an initializer", decl.span)
        self.globals.names[decl.name] = _Symbol(decl.type_name, g.storage == "const",
                                                init=init if g.storage == "const" else None,
                                                storage=g.storage, provided=provided)
        if g.storage != "const":
            self.variables.append(Global(decl.name, decl.type_name, g.storage, init, decl.span,
                                         g.hints, provided))
        return decl.replace(init=init)

    def function(self, fn: ast.Function) -> ast.Function:
        if fn.name in self.functions:
            return self.functions[fn.name]
        if fn.name in self.call_stack:
            raise UnsupportedError(f"recursion is not supported ({' -> '.join(self.call_stack)}"
                                   f" -> {fn.name})", fn.span)
        self.call_stack.append(fn.name)
        saved = self.return_type, self.privileged, self.loop_depth
        self.loop_depth = 0
        self.return_type = fn.return_type
        self.privileged = id(fn) in self.provided
        scope = _Scope(self.globals)
        for p in fn.params:
            _check_identifier(p.name, p.span, self.privileged)
            if p.type_name == "void" or p.name in scope.names:
                raise ShaderTypeError(f"bad parameter {p.name!r}", p.span)
            if T.is_sampler(p.type_name):
                raise UnsupportedError(f"parameter {p.name!r}: {TEXTURE_ADVICE}", p.span)
            scope.names[p.name] = _Symbol(p.type_name, False, storage="param")
        self.effects[fn.name] = any(p.writes for p in fn.params)
        if fn.body is None:  # (only definitions are checked: self.signatures holds no other)
            raise ShaderNameError(f"{fn.name}() is declared but never defined", fn.span)
        body = self.block(fn.body, scope)
        if fn.return_type != "void" and not _always_returns(body):
            raise ShaderTypeError(f"function {fn.name!r} may end without returning a value",
                                  fn.span)
        self.return_type, self.privileged, self.loop_depth = saved
        self.call_stack.pop()
        typed = fn.replace(body=body)
        self.functions[fn.name] = typed
        return typed

    # --- statements --------------------------------------------------------
    def block(self, block: ast.Block, scope: _Scope) -> ast.Block:
        inner = _Scope(scope)
        return block.replace(body=tuple(self.stmt(s, inner) for s in block.body))

    def stmt(self, s: ast.Stmt, scope: _Scope) -> ast.Stmt:
        method = getattr(self, "stmt_" + type(s).__name__)
        return method(s, scope)

    def stmt_Block(self, s, scope):
        return self.block(s, scope)

    def stmt_Declare(self, s: ast.Declare, scope):
        _check_identifier(s.name, s.span, self.privileged)
        if s.type_name == "void":
            raise ShaderTypeError("variables cannot be void", s.span)
        if s.name in scope.names:
            raise ShaderNameError(f"{s.name!r} is already declared in this scope", s.span)
        s = self.array_length(s, scope)
        init = None
        if s.init is not None:
            init = self.assignable(self.expr(s.init, scope), s.type_name, s.span)
            if s.const:
                self.require_constant(init, scope)
        elif s.const:
            raise ShaderTypeError(f"const {s.name!r} needs an initializer", s.span)
        scope.names[s.name] = _Symbol(s.type_name, s.const, init=init if s.const else None)
        return s.replace(init=init)

    def stmt_Assign(self, s: ast.Assign, scope):
        sym = scope.lookup(s.name)
        if sym is None:
            raise self.undeclared(s.name, s.span)
        path, fields = self.lvalue_path(sym.ty, s.path, s.fields, s.span, scope)
        s = s.replace(fields=fields)
        target = self.writable(s.name, sym, s.fields, s.span, path)
        value = self.expr(s.value, scope)
        if s.op == "=":
            value = self.assignable(value, target, s.span)
        else:
            result = self.arith_type(s.op[:-1], target, value.ty, s.span)
            if result != target:
                raise ShaderTypeError(f"{target} {s.op} {value.ty} gives {result}, which cannot be "
                                      f"stored in {s.name!r}", s.span)
            if value.ty == "int" and (T.is_float(target) or T.is_matrix(target)):
                value = convert(value, "float")
        return s.replace(value=value, path=path)

    def lvalue_path(self, ty: str, path, fields: str, span: Span, scope):
        """The typed accessors of an assignment's target and its swizzle: a member name of a
        struct stays in the path, one of a vector is the swizzle (and must come last)."""
        typed: list[ast.Expr | str] = []
        for k, accessor in enumerate(path):
            if isinstance(accessor, str) and not T.is_struct(ty):
                if k != len(path) - 1 or fields:
                    raise UnsupportedError(f"a swizzle (.{accessor}) can only come last in "
                                           "what is assigned", span)
                return tuple(typed), accessor
            if isinstance(accessor, str):
                ty = self.member_type(ty, accessor, span)
                typed.append(accessor)
            else:
                index = self.index_value(accessor, scope)
                ty = self.indexed_type(ty, index, span)
                typed.append(index)
        return tuple(typed), fields

    def writable(self, name: str, sym: _Symbol, fields: str, span: Span,
                 path: tuple[ast.Expr, ...] = ()) -> str:
        """The type stored by writing ``name[path...].fields``, or why it cannot be written."""
        if sym.const or sym.counter:
            what = "loop counter" if sym.counter else "const"
            raise ShaderTypeError(f"cannot assign to {what} {name!r}", span)
        if sym.storage == "uniform" or (sym.storage == "in" and not self.privileged):
            what = "a uniform" if sym.storage == "uniform" else "an input of the fragment shader"
            raise ShaderTypeError(f"cannot assign to {name!r}: it is {what}, read-only", span)
        if sym.storage not in ("local", "param") and self.call_stack:
            self.effects[self.call_stack[-1]] = True
        ty = sym.ty
        for index in path:
            ty = self.member_type(ty, index, span) if isinstance(index, str) else \
                self.indexed_type(ty, index, span)
        if not fields:
            return ty
        idx = self.swizzle_index(ty, fields, span)
        if len(set(idx)) != len(idx):
            raise ShaderTypeError(f"swizzle .{fields} repeats a component and cannot be "
                                  "assigned", span)
        return T.vector_of(T.scalar_kind(ty), len(idx))

    def stmt_ExprStmt(self, s, scope):
        return s.replace(expr=self.expr(s.expr, scope, void=True))

    def stmt_If(self, s: ast.If, scope):
        cond = self.condition(s.cond, scope)
        then = self.stmt(s.then, _Scope(scope))
        otherwise = self.stmt(s.otherwise, _Scope(scope)) if s.otherwise is not None else None
        return s.replace(cond=cond, then=then, otherwise=otherwise)

    def stmt_For(self, s: ast.For, scope):
        if s.init is None or s.cond is None or s.step is None:
            return self.general_for(s, scope)
        inner = _Scope(scope)
        # The counter lives in the loop's scope, not in a block of its own.
        init = s.init.replace(body=tuple(self.stmt(x, inner) for x in s.init.body)) if isinstance(
            s.init, ast.Block) else self.stmt(s.init, inner)
        counter = _loop_counter(init)
        if counter is None or _writes(s.body, counter.name):  # (i++ in the body: not counted)
            return self.general_for(s, scope)
        cond = self.condition(s.cond, inner)
        step = self.stmt(s.step, inner)
        try:
            values = unroll_values(counter, cond, step, lambda n: _const_init(scope, n), s.span)
        except NotCounted:
            return self.general_for(s, scope)
        inner.names[counter.name].counter = True
        outer = self.unrolled
        self.unrolled *= max(len(values), 1)
        if self.unrolled > MAX_UNROLLED:
            raise UnsupportedError(f"nested loops unroll to {self.unrolled} iterations of this body "
                                   f"(the limit is {MAX_UNROLLED})", s.span)
        self.loop_depth += 1
        body = self.stmt(s.body, _Scope(inner))
        self.loop_depth -= 1
        self.unrolled = outer
        return s.replace(init=init, cond=cond, step=step, body=body, counter_values=values)

    def general_for(self, s: ast.For, scope):
        """A for loop that is not a counted one (its counter declared outside it, a bound read
        from a uniform, a condition on more than a counter, parts left out) is the while
        loop it stands for: ``{ init; while (cond) { body } }`` with the step run after each
        iteration, also where the body continued."""
        cond = s.cond if s.cond is not None else ast.Literal(True, "bool", span=s.span)
        loop = ast.While(cond, s.body, False, s.span, s.step)
        init = () if s.init is None else s.init.body if isinstance(s.init, ast.Block) else (
            s.init,)  # (a declaration list: in the loop's own scope)
        return self.stmt(ast.Block(tuple(init) + (loop,), s.span), scope)

    def stmt_While(self, s: ast.While, scope):
        cond = self.condition(s.cond, scope)
        self.no_effects(cond, "a while condition", assignments=True)
        self.loop_depth += 1
        body = self.stmt(s.body, _Scope(scope))
        step = self.stmt(s.step, _Scope(scope)) if s.step is not None else None
        self.loop_depth -= 1
        return s.replace(cond=cond, body=body, step=step)

    def stmt_Switch(self, s: ast.Switch, scope):
        selector = self.expr(s.selector, scope)
        if selector.ty not in ("int", "uint"):
            raise ShaderTypeError(f"a switch selects on an int or uint, not {selector.ty}",
                                  s.selector.span)
        for clause in s.clauses:
            for kind, label in clause.labels:
                if kind == "case":
                    self.require_constant(self.expr(label, scope), scope)
        self.loop_depth += 1  # (its own loop: break leaves the switch)
        try:
            return self.stmt(lower_switch(s, selector.ty), scope)
        finally:
            self.loop_depth -= 1

    def stmt_Break(self, s: ast.Break, scope):
        if not self.loop_depth:
            raise ShaderTypeError("'break' outside a loop", s.span)
        return s

    def stmt_Continue(self, s: ast.Continue, scope):
        if not self.loop_depth:
            raise ShaderTypeError("'continue' outside a loop", s.span)
        return s

    def stmt_Return(self, s: ast.Return, scope):
        if self.return_type == "void":
            if s.value is not None:
                raise ShaderTypeError("a void function returns no value", s.value.span)
            return s
        if s.value is None:
            raise ShaderTypeError(f"return needs a value of type {self.return_type}", s.span)
        value = self.assignable(self.expr(s.value, scope), self.return_type, s.span)
        return s.replace(value=value)

    # --- expressions -------------------------------------------------------
    def expr(self, e: ast.Expr, scope: _Scope, void: bool = False) -> ast.Expr:
        typed = getattr(self, "expr_" + type(e).__name__)(e, scope)
        if typed.ty == "void" and not void:
            name = cast(ast.Call, e).name  # (only a call has type void)
            raise ShaderTypeError(f"{name}() returns void: it has no value to use", e.span)
        return typed

    def expr_Literal(self, e, scope):
        if e.kind == "float" and (e.value != 0 or _written_nonzero(e.span)):
            with np.errstate(over="ignore", under="ignore"):
                stored = np.float32(e.value)
            if not np.isfinite(stored) or stored == 0:  # (1e400 is inf, 1e-400 zero, already)
                self.warnings.append(ShaderWarning(
                    f"this float literal is {'infinite' if stored else 'zero'} as a float "
                    "(32 bits: up to 3.4e38, down to 1.4e-45)", e.span))
        return e.replace(ty=e.kind)

    def expr_Var(self, e, scope):
        sym = scope.lookup(e.name)
        if sym is None:
            if e.name in self.overloads or bi.lookup(e.name):
                raise ShaderNameError(f"{e.name!r} is a function; call it with ()", e.span)
            raise self.undeclared(e.name, e.span)
        if T.is_sampler(sym.ty):
            raise UnsupportedError(f"{e.name!r} is a {sym.ty}: {TEXTURE_ADVICE}", e.span)
        return e.replace(ty=sym.ty)

    def undeclared(self, name: str, span: Span) -> ShaderError:
        return ShaderNameError(f"undeclared variable {name!r}", span, note=provider_note(name))

    def expr_Unary(self, e, scope):
        operand = self.expr(e.operand, scope)
        if e.op == "!":
            if operand.ty != "bool":
                raise ShaderTypeError(f"'!' needs a bool, not {operand.ty}", e.span)
        elif e.op == "~":
            if not T.is_integer(_ty(operand)):
                raise ShaderTypeError(f"'~' needs an int or uint, not {operand.ty}", e.span)
        elif T.scalar_kind(_ty(operand)) == "bool" or T.is_array(_ty(operand)):
            raise ShaderTypeError(f"unary '{e.op}' needs a number, not {operand.ty}", e.span)
        return e.replace(operand=operand, ty=operand.ty)

    def expr_Binary(self, e: ast.Binary, scope):
        left, right = self.expr(e.left, scope), self.expr(e.right, scope)
        op = e.op
        if op in ("&&", "||"):
            if left.ty != "bool" or right.ty != "bool":
                raise ShaderTypeError(f"'{op}' needs bool operands, not {left.ty} and {right.ty}",
                                      e.span)
            self.no_effects(right, f"the right operand of '{op}'")
            return e.replace(left=left, right=right, ty="bool")
        if op in ("==", "!="):
            if any(T.is_array(t) or T.is_struct(t) for t in (_ty(left), _ty(right))):
                if left.ty != right.ty:  # (GLSL: of the same type; every member equal)
                    raise ShaderTypeError(f"'{op}' compares values of one type, not {left.ty} "
                                          f"and {right.ty}", e.span)
                return e.replace(left=left, right=right, ty="bool")
            if T.size(_ty(left)) > 1 or T.size(_ty(right)) > 1 or T.is_matrix(_ty(left)) or \
                    T.is_matrix(_ty(right)):  # every component equal (or not)
                if left.ty != right.ty:
                    raise ShaderTypeError(f"'{op}' compares values of one type, not {left.ty} "
                                          f"and {right.ty}", e.span)
                return e.replace(left=left, right=right, ty="bool")
            left, right = self.unify_scalars(left, right, op, e.span)
            return e.replace(left=left, right=right, ty="bool")
        if op in COMPARE:
            if left.ty not in T.SCALARS[:3] or right.ty not in T.SCALARS[:3]:
                raise ShaderTypeError(f"'{op}' compares int, uint or float scalars, not "
                                      f"{left.ty} and {right.ty} (lessThan() and the like "
                                      "compare vectors)", e.span)
            left, right = self.unify_scalars(left, right, op, e.span)
            site = None
            if left.ty == "float" and not _is_constant_syntax(e, scope):
                # a float comparison is a step of a difference: a band-limiting candidate
                site = self.new_site("cmp", e.span)
            return e.replace(left=left, right=right, ty="bool", site=site)
        ty = self.arith_type(op, left.ty, right.ty, e.span)
        if op not in ("<<", ">>"):  # the implicit conversions: int → uint → float
            left, right = _widened(left, ty), _widened(right, ty)
        site = None
        if op == "*" and T.is_float(ty) and left == right and not self.constant(left):
            site = self.new_site("sq", e.span)
        return e.replace(left=left, right=right, ty=ty, site=site)

    def expr_Conditional(self, e, scope):
        cond = self.condition(e.cond, scope)
        a, b = self.expr(e.then, scope), self.expr(e.otherwise, scope)
        for branch in (a, b):
            self.no_effects(branch, "a branch of ?:")
        if a.ty != b.ty:
            if {a.ty, b.ty} == {"int", "float"}:
                a, b = convert(a, "float"), convert(b, "float")
            else:
                raise ShaderTypeError(f"the branches of ?: have types {a.ty} and {b.ty}", e.span)
        return e.replace(cond=cond, then=a, otherwise=b, ty=a.ty)

    def expr_Swizzle(self, e, scope):
        base = self.expr(e.base, scope)
        if T.is_struct(_ty(base)):
            return ast.Member(base, e.fields, ty=self.member_type(_ty(base), e.fields, e.span),
                              span=e.span)
        idx = self.swizzle_index(base.ty, e.fields, e.span)
        return e.replace(base=base, ty=T.vector_of(T.scalar_kind(_ty(base)), len(idx)))

    def member_type(self, ty: str, name: str, span: Span) -> str:
        for field_name, field_ty in T.fields(ty):
            if field_name == name:
                return field_ty
        names = ", ".join(n for n, _ in T.fields(ty))
        raise ShaderNameError(f"struct {T.struct_name(ty)} has no field {name!r} (it has "
                              f"{names})", span)

    def expr_AssignExpr(self, e: ast.AssignExpr, scope):
        parts = ast.lvalue_parts(e.target)
        if parts is None:
            raise ShaderTypeError("only a variable, or an element, member or swizzle of one, can "
                                  "be assigned to", e.target.span)
        name, path, fields = parts
        stmt = self.stmt_Assign(ast.Assign(name, "", e.op, e.value, e.span,
                                           path + ((fields,) if fields else ())), scope)
        read = self.expr(e.target, scope)
        if e.post:  # x++ is x's value before: the new one less the step
            back = ast.Binary("-" if e.op == "+=" else "+", e.target, e.value, span=e.span)
            read = self.assignable(self.expr(back, scope), _ty(read), e.span)
        return e.replace(stmt=stmt, read=read, ty=read.ty)

    def expr_Index(self, e: ast.Index, scope):
        base = self.expr(e.base, scope)
        index = self.index_value(e.index, scope)
        return e.replace(base=base, index=index, ty=self.indexed_type(_ty(base), index, e.span))

    def index_value(self, e: ast.Expr, scope) -> ast.Expr:
        index = self.expr(e, scope)
        if index.ty not in T.INTEGERS:
            raise ShaderTypeError(f"an index must be an int, not {index.ty}", e.span)
        return convert(index, "int")

    def indexed_type(self, ty: str, index: ast.Expr, span: Span) -> str:
        """The type of ``value[index]`` for a ``ty`` value; a constant index is bounds-checked
        (a computed one is clamped to the valid range: out of range is undefined in GLSL)."""
        if T.is_vector(ty):
            part, n = "float", T.size(ty)
        elif T.is_aggregate(ty):
            part, n = T.parts(ty)
        else:
            raise ShaderTypeError(f"cannot index a {ty}", span)
        if isinstance(index, ast.Literal) and not 0 <= index.value < n:
            raise ShaderTypeError(f"index {index.value} is out of range for {ty} (0 to {n - 1})",
                                  index.span)
        return part

    def expr_Construct(self, e: ast.Construct, scope):
        args = tuple(self.expr(a, scope) for a in e.args)
        if not args:
            raise ShaderTypeError(f"{e.type_name}() needs arguments", e.span)
        if T.is_array(e.type_name):
            elem, _ = T.element(e.type_name)
            args = tuple(self.assignable(a, elem, a.span) for a in args)
            return e.replace(args=args, ty=e.type_name)
        if T.is_struct(e.type_name):
            fields = T.fields(e.type_name)
            if len(args) != len(fields):
                raise ShaderTypeError(f"{T.struct_name(e.type_name)}() takes {len(fields)} "
                                      f"values, one per field, got {len(args)}", e.span)
            args = tuple(self.assignable(a, t, a.span) for a, (_, t) in zip(args, fields))
            return e.replace(args=args, ty=e.type_name)
        for a in args:
            if T.is_array(_ty(a)):
                raise ShaderTypeError(f"{e.type_name}() cannot take an array", a.span)
        if T.is_matrix(e.type_name):
            return self.matrix_construct(e, args)
        if T.is_bvec(e.type_name) or T.is_ivec(e.type_name):
            return self.bvec_construct(e, args)
        if any(T.is_matrix(_ty(a)) for a in args):
            raise UnsupportedError(f"{e.type_name}() of a matrix is not supported: take its "
                                   "columns (m[0]) or elements (m[0][1])", e.span)
        if any(a.ty == "bool" for a in args) and T.is_vector(e.type_name):
            raise ShaderTypeError(f"{e.type_name}() takes numbers, not bool", e.span)
        if e.type_name in T.SCALARS:
            if len(args) != 1:
                raise ShaderTypeError(f"{e.type_name}() takes one argument", e.span)
            if T.is_bvec(_ty(args[0])):
                raise ShaderTypeError(f"{e.type_name}() of a {args[0].ty}: take a component "
                                      "(b.x), or all() or any() of it", e.span)
            if args[0].ty == e.type_name:
                return args[0]
            if T.is_vectorlike(_ty(args[0])):  # float(v) takes the first component
                kind = T.scalar_kind(_ty(args[0]))
                args = (ast.Swizzle(args[0], "x", ty=kind, span=args[0].span),)
                if kind == e.type_name:
                    return args[0]
            return e.replace(args=args, ty=e.type_name)
        n = T.size(e.type_name)
        total = sum(T.size(_ty(a)) for a in args)
        single = len(args) == 1
        if not (single and (T.size(_ty(args[0])) == 1 or total >= n)) and total != n:
            raise ShaderTypeError(f"{e.type_name}() needs {n} components, got {total}", e.span)
        if single and T.is_vectorlike(_ty(args[0])) and total > n:
            part = ast.Swizzle(args[0], "xyzw"[:n], span=e.span)
            if T.is_vector(_ty(args[0])):
                return part.replace(ty=e.type_name)
            args = (part.replace(ty=T.vector_of(T.scalar_kind(_ty(args[0])), n)),)
        args = tuple(convert(a, "float") if a.ty in T.INTEGERS else a for a in args)
        return e.replace(args=args, ty=e.type_name)

    def expr_Call(self, e: ast.Call, scope):
        hiding = scope.lookup(e.name)
        if hiding is not None:
            raise ShaderNameError(f"{e.name!r} is a variable here (it hides the function of "
                                  "that name in this scope)", e.span)
        if e.name in self.overloads:
            return self.user_call(e, scope)
        if e.name in TEXTURES:
            raise UnsupportedError(f"{e.name}(): {TEXTURE_ADVICE}", e.span)
        if e.name in bi.EXPANDED:
            return self.expanded_call(e, bi.EXPANDED[e.name], scope)
        args = tuple(self.expr(a, scope) for a in e.args)
        builtin = bi.lookup(e.name)
        if builtin is None and e.name in SCREEN_DERIVATIVES:
            if len(args) != 1 or not T.is_float(_ty(args[0]) if args[0].ty != "int" else "float"):
                given = ", ".join(_ty(a) for a in args)
                raise ShaderTypeError(f"{e.name}() takes one float or float vector, not "
                                      f"({given})", e.span)
            arg = convert(args[0], "float") if args[0].ty == "int" else args[0]
            return e.replace(args=(arg,), ty=arg.ty)
        if builtin is None:
            raise ShaderNameError(f"unknown function {e.name!r}", e.span,
                                  note="builtins: " + ", ".join(sorted({*bi.BUILTINS,
                                                                        *bi.EXPANDED})) +
                                  " (aliases: " + ", ".join(sorted(bi.ALIASES)) + ")")
        args, ty = match_builtin(builtin, args, e.span)
        site = None
        if (builtin.candidate or builtin.becomes_candidate) and T.is_float(ty) and not all(
                map(self.constant, args)):
            site = self.new_site(builtin.name, e.span)
        return e.replace(name=builtin.name, args=args, ty=ty, site=site)

    def bvec_construct(self, e: ast.Construct, args) -> ast.Construct | ast.Swizzle:
        """``bvecN(...)``, ``ivecN(...)``, ``uvecN(...)``: one scalar for every component, or N
        components of scalars and vectors of any kind, each converted (a bool true where not 0,
        an int truncated)."""
        n = T.size(e.type_name)
        total = sum(T.size(a.ty) for a in args)
        if any(T.is_matrix(a.ty) for a in args) or not (
                total == n or len(args) == 1 and (total == 1 or total > n)):
            raise ShaderTypeError(f"{e.type_name}() needs {n} components, got {total}", e.span)
        if len(args) == 1 and total > n:
            kind = T.scalar_kind(args[0].ty)
            part = ast.Swizzle(args[0], "xyzw"[:n], ty=T.vector_of(kind, n), span=e.span)
            return part if part.ty == e.type_name else e.replace(args=(part,), ty=e.type_name)
        return e.replace(args=args, ty=e.type_name)

    def matrix_construct(self, e: ast.Construct, args) -> ast.Construct:
        """``matN(s)``: s on the diagonal; ``matN(m)``: m's upper left, the identity beyond it;
        else N·N components, column by column, from scalars and vectors."""
        n = T.columns(e.type_name)
        if any(a.ty == "bool" for a in args):
            raise ShaderTypeError(f"{e.type_name}() takes numbers, not bool", e.span)
        if len(args) == 1 and (args[0].ty in ("int", "float") or T.is_matrix(args[0].ty)):
            return e.replace(args=(convert(args[0], "float") if args[0].ty == "int" else
                                   args[0],), ty=e.type_name)
        if any(T.is_matrix(a.ty) for a in args):
            raise ShaderTypeError(f"{e.type_name}() takes one matrix, or scalars and vectors",
                                  e.span)
        total = sum(T.size(a.ty) for a in args)
        if total != n * n:
            raise ShaderTypeError(f"{e.type_name}() needs {n * n} components, got {total}",
                                  e.span)
        args = tuple(convert(a, "float") if a.ty == "int" else a for a in args)
        return e.replace(args=args, ty=e.type_name)

    def expanded_call(self, e: ast.Call, fn: bi.ExpandedFunction, scope) -> ast.Call:
        """A call of a builtin elaboration writes out (clbl.builtins.EXPANDED)."""
        args = tuple(self.expr(a, scope) for a in e.args)
        args = tuple(convert(a, "float") if a.ty == "int" and p in "FG" else a
                     for a, p in zip(args, fn.params + " " * len(args)))
        letters = {"M": "a matrix", "V": "a vector", "F": "float", "G": "genType",
                   "B": "a bvec", "i": "int or ivec", "u": "uint or uvec",
                   "N": "a vector of numbers", "A": "a vector"}
        kinds = {"M": T.is_matrix, "V": T.is_vector, "F": lambda t: t == "float",
                 "G": T.is_float, "B": T.is_bvec,
                 "N": lambda t: T.is_vectorlike(t) and not T.is_bvec(t), "A": T.is_vectorlike,
                 "i": lambda t: T.is_integer(t) and T.scalar_kind(t) == "int",
                 "u": lambda t: T.is_integer(t) and T.scalar_kind(t) == "uint"}
        ok = len(args) == len(fn.params) and all(
            kinds[p](a.ty) and len({b.ty for b, q in zip(args, fn.params) if q == p}) == 1
            for a, p in zip(args, fn.params))
        if not ok:
            given = ", ".join(_ty(a) for a in args)
            expected = f"{fn.name}({', '.join(letters[p] for p in fn.params)})"
            raise ShaderTypeError(f"no form of {fn.name}() takes ({given}); expected {expected}"
                                  " (arguments of one letter of one type)", e.span)
        first = _ty(args[0])
        size = T.columns(first) if T.is_matrix(first) else T.size(first)
        ty = {"M": T.mat_of(size), "F": "float", "G": first, "B": T.bvec_of(size),
              "b": "bool", "I": T.vector_of("int", size), "U": T.vector_of("uint", size),
              "f": T.vec_of(size)}[fn.result]
        site = None
        if fn.compares and T.is_float(first) and not all(map(self.constant, args)):
            site = self.new_site("cmp", e.span)
        return e.replace(args=args, ty=ty, site=site)

    def array_length(self, decl: ast.Declare, scope) -> ast.Declare:
        """A declaration of ``elem[]``: its length from its length expression (a constant
        int) or from its initializer (``float a[] = float[](...)``)."""
        if not decl.type_name.endswith("[]"):
            return decl
        element = decl.type_name[:-2]
        if decl.length is None:
            if decl.init is None:
                raise ShaderTypeError(f"array {decl.name!r} needs a length or an initializer",
                                      decl.span)
            init = self.expr(decl.init, scope)
            if not T.is_array(_ty(init)):
                raise ShaderTypeError(f"array {decl.name!r} is initialized with a {init.ty}",
                                      decl.span)
            length = T.element(_ty(init))[1]
        else:
            value = const_scalar(decl.length, lambda n: _const_init(scope, n),
                                 "an array's length must be a constant int")
            if not isinstance(value, np.integer) or value <= 0:
                raise ShaderTypeError(f"array {decl.name!r} must have a positive int length",
                                      decl.length.span)
            length = int(value)
        return decl.replace(type_name=T.array_of(element, length), length=None)

    # --- helpers -----------------------------------------------------------
    def user_call(self, e: ast.Call, scope):
        fn = self.resolve(e, [self.expr(a, scope) for a in e.args])
        if fn.name in self.call_stack:
            raise UnsupportedError(f"recursion is not supported ({' -> '.join(self.call_stack)}"
                                   f" -> {e.name})", e.span)
        args = tuple(self.out_arg(a, p, scope) if p.writes else
                     self.assignable(self.expr(a, scope), p.type_name, a.span)
                     for a, p in zip(e.args, fn.params))
        self.function(fn)
        if self.effects.get(fn.name) and self.call_stack:
            self.effects[self.call_stack[-1]] = True
        return e.replace(name=fn.name, args=args, ty=fn.return_type)

    def out_arg(self, a: ast.Expr, p: ast.Param, scope) -> ast.Expr:
        """An argument of an out or inout parameter: a variable or a swizzle of one, of the
        parameter's type exactly."""
        target = ast.lvalue_parts(a)
        if target is None:
            raise ShaderTypeError(f"the argument of {p.qualifier} parameter {p.name!r} must be a "
                                  "variable (or a swizzle or element of one) to write to", a.span)
        name, path, fields = target
        sym = scope.lookup(name)
        if sym is None:
            raise self.undeclared(name, a.span)
        path, fields = self.lvalue_path(sym.ty, path + ((fields,) if fields else ()), "",
                                        a.span, scope)
        ty = self.writable(name, sym, fields, a.span, path)
        if ty != p.type_name:
            raise ShaderTypeError(f"{p.qualifier} parameter {p.name!r} is {p.type_name}; the "
                                  f"argument is {ty}", a.span)
        return self.expr(a, scope)

    def no_effects(self, e: ast.Expr, where: str, assignments: bool = False):
        """Refuses calls that write variables in ``e`` (and, unless ``assignments``,
        assignments: a while condition's ``++i`` runs each time it is tested, a ?: branch's
        would run only where the branch is taken).  A subexpression found free of both is
        not walked again: a chain of ``?:`` or ``&&`` checks each node once."""
        for node in _walk_expr(e, self.pure):
            if isinstance(node, ast.AssignExpr) and not assignments:
                raise UnsupportedError(f"an assignment in {where} is not supported: assign in a "
                                       "statement of its own", node.span)
            if isinstance(node, ast.Call) and self.effects.get(node.name):
                raise UnsupportedError(f"{node.name}() writes to variables (out parameters or "
                                       f"globals); calling it in {where} is not supported: call "
                                       "it in a statement of its own", node.span)
        if not assignments:
            self.pure[id(e)] = e  # (kept alive, so the id is not reused)

    def condition(self, e, scope):
        cond = self.expr(e, scope)
        if cond.ty != "bool":
            raise ShaderTypeError(f"condition must be bool, not {cond.ty}", e.span)
        return cond

    def assignable(self, value: ast.Expr, target: str, span: Span) -> ast.Expr:
        if value.ty == target:
            return value
        kinds = (T.scalar_kind(_ty(value)), T.scalar_kind(target))
        plain = all(not T.is_aggregate(t) or T.is_vectorlike(t) for t in (_ty(value), target))
        if plain and T.size(_ty(value)) == T.size(target) and set(kinds) <= set(_RANK) and \
                _RANK[kinds[0]] < _RANK[kinds[1]]:
            return convert(value, target)  # int → uint → float, componentwise
        if value.ty == "int" and T.is_float(target):
            return convert(convert(value, "float"), target) if target != "float" else convert(
                value, "float")
        raise ShaderTypeError(f"cannot use a {T.display(_ty(value))} value as {T.display(target)}",
                              value.span or span)

    def arith_type(self, op, a, b, span) -> str:
        if op not in ARITH:
            return _number_type(op, a, b, span)
        if "bool" in (a, b) or T.is_array(a) or T.is_array(b) or T.is_bvec(a) or T.is_bvec(b):
            raise ShaderTypeError(f"'{op}' needs numbers, not {a} and {b}", span)
        if T.is_matrix(a) or T.is_matrix(b):
            return _matrix_arith(op, a, b, span)
        return _number_type(op, a, b, span)

    def unify_scalars(self, left, right, op, span):
        if left.ty == right.ty:
            return left, right
        if {left.ty, right.ty} <= set(_RANK):
            ty = max(left.ty, right.ty, key=_RANK.__getitem__)
            return _widened(left, ty), _widened(right, ty)
        raise ShaderTypeError(f"'{op}' cannot compare {left.ty} and {right.ty}", span)

    def swizzle_index(self, ty, fields, span):
        if ty not in T.FLOAT_TYPES and not T.is_vectorlike(ty):
            raise ShaderTypeError(f"cannot swizzle a {ty}", span)
        idx = T.swizzle_indices(fields)
        if idx is None or not 1 <= len(idx) <= 4:
            raise ShaderTypeError(f"invalid swizzle .{fields}", span)
        if max(idx) >= T.size(ty):
            raise ShaderTypeError(f".{fields} is out of range for {ty}", span)
        return idx

    def new_site(self, name, span) -> int:
        site = len(self.sites)
        self.sites[site] = Site(site, name, span)
        return site

    def constant(self, e: ast.Expr) -> bool:
        """Built only from literals (:func:`_is_constant_syntax` without a scope), memoized."""
        return _is_constant_syntax(e, None, self.constant_memo)

    def require_constant(self, e: ast.Expr, scope: _Scope):
        if not _is_constant_syntax(e, scope):
            raise UnsupportedError("a const initializer must be a constant expression", e.span)



def _written_nonzero(span) -> bool:
    """Whether a float literal's text has a nonzero digit before its exponent (1e-400, which
    even a double holds as 0)."""
    if span is None or span.line != span.end_line:
        return False
    text = span.source_line()[span.column - 1:span.end_column - 1].lower()
    return any(c in "123456789" for c in text.split("e")[0])


def _ty(e: ast.Expr) -> str:
    """A checked expression's type: every expression :meth:`TypeChecker.expr` returns has one."""
    return cast(str, e.ty)


# GLSL's implicit conversions (desktop GLSL; ES has none, so an ES shader never relies on them)
_RANK = {"int": 0, "uint": 1, "float": 2}


def _widened(e: ast.Expr, ty: str) -> ast.Expr:
    """``e`` converted to the kind of number of ``ty`` (keeping its size)."""
    kind = T.scalar_kind(ty)
    if T.is_matrix(ty):
        kind = "float"
    if T.scalar_kind(_ty(e)) == kind or T.is_matrix(_ty(e)):
        return e
    return convert(e, T.vector_of(kind, T.size(_ty(e))))


def _number_type(op: str, a: str, b: str, span) -> str:
    """The type of ``a op b`` of scalars and vectors of numbers: the wider kind (int → uint →
    float), a scalar broadcast over a vector; ``% & | ^`` take integers only, and a shift has
    its left operand's type and an amount of either kind."""
    ka, kb = T.scalar_kind(a), T.scalar_kind(b)
    integer_op = op in ("%", "&", "|", "^", "<<", ">>")
    if ka not in _RANK or kb not in _RANK or T.is_aggregate(a) and not T.is_vectorlike(a) or \
            T.is_aggregate(b) and not T.is_vectorlike(b):
        raise ShaderTypeError(f"'{op}' needs numbers, not {a} and {b}", span)
    if integer_op and "float" in (ka, kb):
        hint = "; use mod() for floats" if op == "%" else ""
        raise ShaderTypeError(f"'{op}' needs int or uint operands, not {a} and {b}{hint}", span)
    n, m = T.size(a), T.size(b)
    if op in ("<<", ">>"):
        if m > 1 and m != n:
            raise ShaderTypeError(f"'{op}' shifts a {a} by a {b}: the amount is a scalar or a "
                                  "vector of the same size", span)
        return a
    if n > 1 and m > 1 and n != m:
        raise ShaderTypeError(f"'{op}' cannot combine {a} and {b}", span)
    return T.vector_of(max(ka, kb, key=_RANK.__getitem__), max(n, m))  # (both in _RANK)


def _matrix_arith(op: str, a: str, b: str, span) -> str:
    """The type of ``a op b`` where one is a matrix: linear algebra for ``*`` of a matrix by a
    matrix or a vector of its size, componentwise otherwise (with a scalar, or + - / of two
    matrices of one size)."""
    a = "float" if a == "int" else a
    b = "float" if b == "int" else b
    if a == b:
        return a
    if a == "float" or b == "float":
        return b if a == "float" else a
    if op == "*":
        m, v = (a, b) if T.is_matrix(a) else (b, a)
        if T.is_vector(v) and T.size(v) == T.columns(m):
            return v
    raise ShaderTypeError(f"'{op}' cannot combine {a} and {b}", span)


def resolve_structs(program: ast.Program) -> ast.Program:
    """``program`` with every struct's name, wherever a type is written, replaced by its type
    with the layout spelled out (clbl.lang.types.is_struct); items without a struct are the
    same objects (the convention's provided items are known by identity)."""
    defs = [item for item in program.items if isinstance(item, ast.StructDef)]
    if not defs:
        return program
    table: dict[str, str] = {}

    def resolve(ty: str, span) -> str:
        if ty.endswith("]"):
            head, _, rest = ty.partition("[")
            return resolve(head, span) + "[" + rest
        return table.get(ty, ty)

    for d in defs:
        _check_identifier(d.name, d.span)
        if d.name in table or d.name in T.ALL_TYPES:
            raise ShaderNameError(f"struct {d.name!r} is already defined", d.span)
        names = [n for _, n in d.fields]
        if len(set(names)) != len(names):
            raise ShaderNameError(f"struct {d.name!r} has two fields of one name", d.span)
        fields = [(n, resolve(t, d.span)) for t, n in d.fields]
        for n, t in fields:
            if t in ("void",) or T.is_sampler(t) or t == d.name:
                raise ShaderTypeError(f"field {n!r} of struct {d.name!r} cannot be {t}", d.span)
        table[d.name] = T.struct_of(d.name, fields)

    def retype(node):
        if isinstance(node, tuple):
            items = tuple(retype(x) for x in node)
            return node if all(a is b for a, b in zip(items, node)) else items
        if not isinstance(node, ast.Node) or isinstance(node, ast.StructDef):
            return node
        changes = {}
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            if f.name in ("type_name", "return_type") and isinstance(value, str):
                new = resolve(value, node.span)
            elif f.name in ("span", "source", "preprocessed"):
                continue
            else:
                new = retype(value)
            if new is not value:
                changes[f.name] = new
        return node.replace(**changes) if changes else node

    return program.replace(items=retype(program.items))


def _param_types(fn: ast.Function) -> str:
    return ", ".join(p.type_name for p in fn.params)


def _mangled(fn: ast.Function) -> str:
    """An overload's internal name (``mod289__vec3``): never a user's, who cannot write '__'."""
    return f"{fn.name}__{'_'.join(p.type_name for p in fn.params) or 'void'}"


def _walk_expr(e: ast.Expr, skip: dict | None = None):
    """Every expression node below ``e`` (itself first, then its operands in order), without
    recursion, leaving out the subtrees whose ids are in ``skip``."""
    stack = [e]
    while stack:
        node = stack.pop()
        if skip is not None and id(node) in skip:
            continue
        yield node
        kids = [getattr(node, name, None) for name in _OPERANDS]
        kids += getattr(node, "args", ())
        stmt = getattr(node, "stmt", None)
        if isinstance(stmt, ast.Assign):
            kids.append(stmt.value)
        stack.extend(k for k in reversed(kids) if isinstance(k, ast.Expr))


_OPERANDS = ("operand", "left", "right", "cond", "then", "otherwise", "base", "index", "read")


def lower_switch(s: ast.Switch, ty: str) -> ast.Stmt:
    """``switch`` as the statements it runs: a loop of one iteration (so that ``break`` leaves
    it) whose clauses each run where an earlier one ran without breaking (falling through) or
    where one of its labels matches; ``default`` matches where no case does.  Its variables are
    named with '#', which no source name holds."""
    at = f"{s.span.line}:{s.span.column}"
    sel, ran, once = f"switch#{at}", f"ran#{at}", f"once#{at}"
    cases = [v for c in s.clauses for kind, v in c.labels if kind == "case"]

    def matches(values, span):
        out = None
        for v in values:
            test = ast.Binary("==", ast.Var(sel, span=v.span), v, span=v.span)
            out = test if out is None else ast.Binary("||", out, test, span=v.span)
        return out

    body: list[ast.Stmt] = [ast.Declare("bool", ran, ast.Literal(False, "bool", span=s.span),
                                        span=s.span)]
    for clause in s.clauses:
        for stmt in clause.body:
            _no_continue(stmt)
        span = clause.span
        cond: ast.Expr = ast.Var(ran, span=span)
        mine = matches([v for kind, v in clause.labels if kind == "case"], span)
        if mine is not None:
            cond = ast.Binary("||", cond, mine, span=span)
        if any(kind == "default" for kind, _ in clause.labels):
            other = matches(cases, span)
            cond = ast.Binary("||", cond, ast.Literal(True, "bool", span=span) if other is None
                              else ast.Unary("!", other, span=span), span=span)
        mark = ast.Assign(ran, "", "=", ast.Literal(True, "bool", span=span), span)
        body.append(ast.If(cond, ast.Block((mark, *clause.body), span), None, span))
    zero, one = ast.Literal(0, "int", span=s.span), ast.Literal(1, "int", span=s.span)
    loop = ast.For(ast.Declare("int", once, zero, span=s.span),
                   ast.Binary("<", ast.Var(once, span=s.span), one, span=s.span),
                   ast.Assign(once, "", "+=", one, s.span), ast.Block(tuple(body), s.span),
                   s.span)
    return ast.Block((ast.Declare(ty, sel, s.selector, span=s.span), loop), s.span)


def _no_continue(stmt: ast.Stmt) -> None:
    """``continue`` in a switch belongs to a loop around it, which the switch's own loop would
    take from it: refused (one inside a loop of the clause's own is that loop's)."""
    if isinstance(stmt, ast.Continue):
        raise UnsupportedError("'continue' inside a switch is not supported: write this switch "
                               "as an if/else chain", stmt.span)
    for child in (getattr(stmt, "body", None), getattr(stmt, "then", None),
                  getattr(stmt, "otherwise", None)):
        if isinstance(child, tuple):
            for c in child:
                _no_continue(c)
        elif isinstance(child, ast.Stmt) and not isinstance(stmt, (ast.For, ast.While)):
            _no_continue(child)


def _const_init(scope: _Scope, name: str) -> ast.Expr | None:
    sym = scope.lookup(name)
    return sym.init if sym is not None and sym.const else None


def _writes(root: ast.Node, name: str) -> bool:
    """Whether a statement below ``root`` assigns to ``name`` (``name = ...``, ``name++``, also
    inside an expression; a variable of that name the body declares counts too)."""
    stack = [root]
    while stack:
        n = stack.pop()
        if isinstance(n, ast.Assign) and n.name == name:
            return True
        if isinstance(n, ast.Node):
            stack.extend(getattr(n, f.name) for f in dataclasses.fields(n) if f.name != "span")
        elif isinstance(n, (tuple, list)):
            stack.extend(n)
    return False


def _loop_counter(init: ast.Stmt) -> ast.Declare | None:
    decls = init.body if isinstance(init, ast.Block) else (init,)
    if len(decls) == 1 and isinstance(decls[0], ast.Declare) and decls[0].type_name in (
            "int", "float") and decls[0].init is not None:
        return decls[0]
    return None


def _always_returns(s: ast.Stmt) -> bool:
    if isinstance(s, ast.Return):
        return True
    if isinstance(s, ast.Block):
        return any(_always_returns(x) for x in s.body)
    if isinstance(s, ast.If):
        return s.otherwise is not None and _always_returns(s.then) and _always_returns(s.otherwise)
    return False


def _is_constant_syntax(e: ast.Expr, scope: _Scope | None = None,
                        memo: dict[int, tuple[ast.Expr, bool]] | None = None) -> bool:
    """True for expressions built only from literals and consts; ``memo`` (for no scope: the
    answer is then the expression's own) keeps each subexpression's, so that a call nested in
    a call nested in ... is walked once."""
    if memo is not None and id(e) in memo:
        return memo[id(e)][1]
    if isinstance(e, ast.Literal):
        answer = True
    elif isinstance(e, ast.Var):
        sym = scope.lookup(e.name) if scope is not None else None
        answer = bool(sym and sym.const)
    elif isinstance(e, ast.Call) and bi.lookup(e.name) is None:
        answer = False
    else:
        children = [getattr(e, n) for n in ("operand", "left", "right", "cond", "then",
                                             "otherwise", "base", "index") if hasattr(e, n)]
        children += list(getattr(e, "args", ()))
        answer = all(_is_constant_syntax(c, scope, memo) for c in children)
    if memo is not None:
        memo[id(e)] = (e, answer)  # (kept alive, so the id is not reused)
    return answer


@deep_stack
def check(program: ast.Program, entry: str = "shade",
          provided: frozenset[int] = frozenset()) -> CheckedShader:
    """Type-check ``program``; raises :class:`ShaderError` subclasses only."""
    try:
        return TypeChecker(resolve_structs(program), entry, provided).check()
    except RecursionError:
        raise too_deep(program.filename, program.source) from None


__all__ = ["CheckedShader", "SCENE_INPUTS", "ShaderError", "Site", "check", "convert"]
