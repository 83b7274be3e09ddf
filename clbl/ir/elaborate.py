"""Elaboration: the typed AST of a shader → one IR expression (a DAG).

Symbolic execution of the entry function: variables map to IR expressions,
helper calls are inlined, loops run over the type checker's counter values,
``if``/``?:`` with a non-constant condition evaluate both sides and merge with
:class:`Select` (docs/method.md section 4), and ``return`` inside branches is
tracked by a *done* condition.  Scalar constants are folded, so loop counters
and ``const`` globals disappear, and a select on a constant condition keeps one
branch only.
"""

from __future__ import annotations

import numpy as np

from clbl import builtins as bi
from clbl.ir import nodes as N
from clbl.lang import ast
from clbl.lang import types as T
from clbl.lang.types import to_int32
from clbl.lang.errors import UnsupportedError
from clbl.lang.typecheck import CheckedShader

_BINOPS = {"+": "add", "-": "sub", "*": "mul", "/": "div", "%": "mod", "<": "lt", "<=": "le",
           ">": "gt", ">=": "ge", "==": "eq", "!=": "ne", "&&": "and", "||": "or"}
_FOLD = {"add": np.add, "sub": np.subtract, "mul": np.multiply, "lt": np.less,
         "le": np.less_equal, "gt": np.greater, "ge": np.greater_equal, "eq": np.equal,
         "ne": np.not_equal, "and": np.logical_and, "or": np.logical_or}
MAX_STEPS = 1_000_000
# Nodes of the elaborated IR: the suite's largest shader has ~560; a loop of 4096 cross
# products unrolled to 49k nodes, and compiling and searching that took over ten minutes.
MAX_NODES = 20_000
_NP = {"float": np.float32, "int": np.int32, "bool": np.bool_}


def const(value, ty: str) -> N.Const:
    """A scalar constant, rounded to its type like the device would."""
    if ty == "int":
        return N.Const(to_int32(value), ty)
    return N.Const(_NP[ty](value).item(), ty)


def is_const(e: N.Expr) -> bool:
    return isinstance(e, N.Const)


def make_op(op: str, args: tuple, ty: str, site=None) -> N.Expr:
    """An operator node, folded when every argument is a scalar constant."""
    if all(map(is_const, args)):
        folded = _fold_op(op, [a.value for a in args], [a.ty for a in args], ty)
        if folded is not None:
            return folded
    if op in ("and", "or"):
        a, b = args
        for x, y in ((a, b), (b, a)):
            if is_const(x):
                return y if x.value == (op == "and") else x
    return N.Op(op, tuple(args), ty, site)


def _fold_op(op, values, types, ty):
    vals = [_NP[t](v) for v, t in zip(values, types)]
    with np.errstate(all="ignore"):
        if op == "neg":
            return const(-vals[0], ty)
        if op == "not":
            return const(not vals[0], ty)
        if op in ("div", "mod") and ty == "int":
            a, b = int(vals[0]), int(vals[1])
            if b == 0:
                # undefined in GLSL, and a constant 1 / 0 left in the OpenCL C fails its build;
                # fold to what the IR's numpy reference computes (ir/evaluate.py): x / 0 = 0,
                # x % 0 = x
                return const(0 if op == "div" else a, ty)
            q = abs(a) // abs(b) * (1 if (a >= 0) == (b >= 0) else -1)
            return const(q if op == "div" else a - q * b, ty)
        if op == "div":
            return const(np.divide(vals[0], vals[1]), ty)
        return const(_FOLD[op](vals[0], vals[1]), ty)


def make_select(cond: N.Expr, then: N.Expr, otherwise: N.Expr) -> N.Expr:
    if is_const(cond):
        return then if cond.value else otherwise
    if then is otherwise or then == otherwise:
        return then
    if then.ty == "bool" and (is_const(then) or is_const(otherwise)):
        # keep conditions as plain boolean algebra (early-return "done" flags):
        # c ? true : x == c || x, c ? x : false == c && x, ...
        if is_const(then):
            return make_op("or", (cond, otherwise), "bool") if then.value else make_op(
                "and", (make_op("not", (cond,), "bool"), otherwise), "bool")
        return make_op("and", (cond, then), "bool") if not otherwise.value else make_op(
            "or", (make_op("not", (cond,), "bool"), then), "bool")
    return N.Select(cond, then, otherwise, then.ty)


def make_call(fn: str, args: tuple, ty: str, site=None) -> N.Expr:
    builtin = bi.BUILTINS[fn]
    folds = not (builtin.geometric or builtin.vector_args) and ty in ("float", "int")
    if folds and all(map(is_const, args)):
        with np.errstate(all="ignore"):
            value = builtin.numpy(*[_NP[a.ty](a.value) for a in args])
        return const(value, ty)
    return N.Call(fn, tuple(args), ty, site)


def make_convert(arg: N.Expr, ty: str) -> N.Expr:
    if arg.ty == ty:
        return arg
    if is_const(arg):
        value = arg.value
        return const(bool(value) if ty == "bool" else value, ty)
    return N.Construct(ty, (arg,))


def make_swizzle(base: N.Expr, indices: tuple[int, ...]) -> N.Expr:
    if isinstance(base, N.Swizzle):  # .xy.x == .x of the original
        return make_swizzle(base.base, tuple(base.indices[i] for i in indices))
    if indices == tuple(range(T.size(base.ty))):
        return base
    if isinstance(base, N.Construct) and len(indices) == 1 and len(base.args) == 1 and T.size(
            base.args[0].ty) == 1:
        return base.args[0]  # vec3(s).y == s
    if isinstance(base, N.Construct) and len(indices) == 1 and all(
            T.size(a.ty) == 1 for a in base.args) and len(base.args) == T.size(base.ty):
        return base.args[indices[0]]
    return N.Swizzle(base, tuple(indices), T.vec_of(len(indices)))


class _Frame:
    """State of one function activation: its return value and done condition."""

    def __init__(self):
        self.ret: N.Expr | None = None
        self.done: N.Expr = N.FALSE

    def copy(self):
        other = _Frame()
        other.ret, other.done = self.ret, self.done
        return other


class Elaborator:
    def __init__(self, shader: CheckedShader, inputs: dict[str, N.Expr] | None = None):
        self.shader = shader
        self.steps = 0
        self.loops: dict = {}  # id(for) -> (for, iterations unrolled over every call)
        self.globals: dict[str, N.Expr] = {}
        for decl in shader.constants:
            self.globals[decl.name] = self.expr(decl.init, [self.globals])
        self.inputs = inputs

    def run(self) -> N.Expr:
        fn = self.shader.entry
        args = [self.inputs[p.name] if self.inputs else N.Input(p.name, p.type_name)
                for p in fn.params]
        return self.call(fn, args)

    def call(self, fn: ast.Function, args) -> N.Expr:
        frame = _Frame()
        env = [self.globals, {p.name: a for p, a in zip(fn.params, args)}]
        self.stmt(fn.body, env, frame)
        return frame.ret

    # statements mutate ``env`` (a list of scopes) and ``frame``
    def stmt(self, s, env, frame):
        if is_const(frame.done) and frame.done.value:
            return  # every path has returned: the rest is dead code
        self.steps += 1
        if self.steps > MAX_STEPS:
            raise UnsupportedError(f"the shader runs more than {MAX_STEPS} statements once loops "
                                   "are unrolled and functions inlined", s.span)
        getattr(self, "stmt_" + type(s).__name__)(s, env, frame)

    def stmt_Block(self, s, env, frame):
        env.append({})
        for x in s.body:
            self.stmt(x, env, frame)
        env.pop()

    def stmt_Declare(self, s, env, frame):
        env[-1][s.name] = self.expr(s.init, env) if s.init is not None else _zero(s.type_name)

    def stmt_Assign(self, s, env, frame):
        scope = next(d for d in reversed(env) if s.name in d)
        old = scope[s.name]
        value = self.expr(s.value, env)
        if s.fields:
            idx = T.swizzle_indices(s.fields)
            target = make_swizzle(old, idx)
            if s.op != "=":
                value = self.arith(s.op[0], target, value)
            scope[s.name] = _assign_components(old, idx, value)
        else:
            scope[s.name] = value if s.op == "=" else self.arith(s.op[0], old, value)

    def stmt_ExprStmt(self, s, env, frame):
        pass  # expressions are pure: a statement of one has no effect

    def stmt_If(self, s, env, frame):
        cond = self.expr(s.cond, env)
        if is_const(cond):
            branch = s.then if cond.value else s.otherwise
            if branch is not None:
                self.stmt(branch, env, frame)
            return
        results = []
        for branch in (s.then, s.otherwise):
            scopes, fr = [dict(d) for d in env], frame.copy()
            if branch is not None:
                self.stmt(branch, scopes, fr)
            results.append((scopes, fr))
        (env_a, fr_a), (env_b, fr_b) = results
        for level, (da, db) in enumerate(zip(env_a, env_b)):
            for name, old in env[level].items():
                env[level][name] = make_select(cond, da[name], db[name])
        frame.ret = _merge_ret(cond, fr_a, fr_b)
        frame.done = make_select(cond, fr_a.done, fr_b.done)

    def stmt_For(self, s, env, frame):
        counter = s.init.body[0] if isinstance(s.init, ast.Block) else s.init
        stmt, done = self.loops.get(id(s), (s, 0))  # by identity: equal loops are distinct
        self.loops[id(s)] = (stmt, done + len(s.counter_values))
        for value in s.counter_values:
            env.append({counter.name: const(value, counter.type_name)})
            self.stmt(s.body, env, frame)
            env.pop()

    def stmt_Return(self, s, env, frame):
        value = self.expr(s.value, env)
        frame.ret = value if frame.ret is None else make_select(frame.done, frame.ret, value)
        frame.done = N.TRUE

    # expressions
    def expr(self, e, env) -> N.Expr:
        return getattr(self, "expr_" + type(e).__name__)(e, env)

    def expr_Literal(self, e, env):
        return const(e.value, e.kind)

    def expr_Var(self, e, env):
        return next(d[e.name] for d in reversed(env) if e.name in d)

    def expr_Unary(self, e, env):
        x = self.expr(e.operand, env)
        if e.op == "+":
            return x
        return self.componentwise("not" if e.op == "!" else "neg", (x,), e.ty)

    def expr_Binary(self, e, env):
        a, b = self.expr(e.left, env), self.expr(e.right, env)
        return self.componentwise(_BINOPS[e.op], (a, b), e.ty, e.site)

    def expr_Conditional(self, e, env):
        return make_select(self.expr(e.cond, env), self.expr(e.then, env),
                           self.expr(e.otherwise, env))

    def expr_Swizzle(self, e, env):
        return make_swizzle(self.expr(e.base, env), T.swizzle_indices(e.fields))

    def expr_Construct(self, e, env):
        args = tuple(self.expr(a, env) for a in e.args)
        if e.type_name in T.SCALARS:
            return make_convert(args[0], e.type_name)
        return N.Construct(e.type_name, args)

    def expr_Call(self, e, env):
        args = tuple(self.expr(a, env) for a in e.args)
        if e.name in self.shader.functions:
            return self.call(self.shader.functions[e.name], args)
        return make_call(e.name, args, e.ty, e.site)

    def arith(self, op, a, b):
        ty = a.ty if T.size(a.ty) >= T.size(b.ty) else b.ty
        if a.ty == "int" and b.ty == "int":
            ty = "int"
        return self.componentwise(_BINOPS[op], (a, b), ty)

    def componentwise(self, op, args, ty, site=None):
        return make_op(op, args, ty, site)


def _zero(ty: str) -> N.Expr:
    if T.is_vector(ty):
        return N.Construct(ty, (const(0.0, "float"),))
    return const(0, ty) if ty != "bool" else N.FALSE


def _assign_components(old: N.Expr, idx, value: N.Expr) -> N.Expr:
    """``old`` with components ``idx`` replaced by ``value``'s (swizzle assignment)."""
    n = T.size(old.ty)
    parts = []
    for i in range(n):
        if i in idx:
            k = idx.index(i)
            parts.append(value if T.size(value.ty) == 1 else make_swizzle(value, (k,)))
        else:
            parts.append(make_swizzle(old, (i,)))
    return N.Construct(old.ty, tuple(parts))


def _merge_ret(cond, fr_a: _Frame, fr_b: _Frame):
    if fr_a.ret is None:
        return fr_b.ret
    if fr_b.ret is None:
        return fr_a.ret
    return make_select(cond, fr_a.ret, fr_b.ret)


def elaborate(shader: CheckedShader, inputs: dict[str, N.Expr] | None = None) -> N.Expr:
    """The IR expression computing ``shader``'s output from its scene inputs."""
    from clbl.lang.parser import too_deep

    from clbl.ir.mapper import walk

    elaborator = Elaborator(shader, inputs)
    try:
        root = elaborator.run()
    except RecursionError:
        raise too_deep(shader.filename, shader.program.source) from None
    nodes = len(walk(root))
    if nodes > MAX_NODES:
        loops = sorted(elaborator.loops.values(), key=lambda loop: -loop[1])
        where = f"; this loop runs {loops[0][1]} iterations" if loops else ""
        raise UnsupportedError(
            f"the shader is {nodes} IR nodes once loops are unrolled and functions inlined "
            f"(at most {MAX_NODES}: compiling and searching more takes minutes){where}",
            loops[0][0].span if loops else shader.entry.span)
    return root


def candidate_sites(root: N.Expr) -> set[int]:
    """Sites of band-limiting candidates that survive elaboration (not folded away)."""
    from clbl.ir.mapper import walk

    return {e.site for e in walk(root) if getattr(e, "site", None) is not None}
