"""Elaboration: the typed AST of a shader → one IR expression (a DAG).

Symbolic execution of the entry function: variables map to IR expressions,
helper calls are inlined, loops run over the type checker's counter values,
``if``/``?:`` with a non-constant condition evaluate both sides and merge with
:class:`Select` (docs/method.md section 4), and ``return`` inside branches is
tracked by a *done* condition.  Scalar constants are folded, so loop counters
and ``const`` globals disappear, and a select on a constant condition keeps one
branch only.

Globals live in the outermost scope, shared by every call: a uniform is its binding (the
scene's time, or an :class:`N.Uniform` of its value), an input or output starts at 0.  An
``out`` parameter starts at 0 and an ``inout`` one at its argument; both are copied back to
the argument when the call returns.  A write that outlives the function (to a global or an
out parameter) after a ``return`` that some pixels took keeps, for those pixels, the value
it had: it is a select on the *done* condition of this call and of every caller.  ``break``
and ``continue`` are conditions of their loop in the same way: once a pixel has broken out (or
skipped the rest of an iteration), a write to a variable that outlives the iteration keeps its
value there, and the unrolling stops at the iteration after which every pixel has broken out.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass
from typing import cast

import numpy as np

from clbl import builtins as bi
from clbl.ir import aggregates as agg
from clbl.ir import expand
from clbl.ir import loops
from clbl.ir import nodes as N
from clbl.ir.make import (NP_TYPES, const, is_const, make_call, make_convert, make_op,
                           make_select, make_swizzle)
from clbl.lang import ast
from clbl.lang import types as T
from clbl.source.errors import UnsupportedError
from clbl.lang.typecheck import CheckedShader
from clbl.ir.mapper import walk
from clbl.source.files import deep_stack, too_deep

_BINOPS = {"+": "add", "-": "sub", "*": "mul", "/": "div", "%": "mod", "<": "lt", "<=": "le",
           ">": "gt", ">=": "ge", "==": "eq", "!=": "ne", "&&": "and", "||": "or",
           "&": "band", "|": "bor", "^": "bxor", "<<": "shl", ">>": "shr"}
_UNOPS = {"-": "neg", "!": "not", "~": "bnot"}
MAX_STEPS = 1_000_000
MAX_ITERATIONS = 1024  # of a while loop (a for loop's: clbl.lang.loops)
# Nodes of the elaborated IR: the suite's largest shader has ~560; a loop of 4096 cross
# products unrolled to 49k nodes, and compiling and searching that took over ten minutes.
MAX_NODES = 20_000
# A counted loop of more iterations than this stays a loop (clbl.ir.loops) rather than unroll;
# where the unrolled shader is still over MAX_NODES, it is elaborated again with the second.
UNROLL_LIMITS = (64, 8)


@dataclass
class _Loop:
    """A running loop: where its pixels broke out (``broken``) and where they left the current
    iteration (``skipped``); ``level``, the index of its first scope in the environment (the
    variables of lower scopes outlive an iteration, so a write to them is a select)."""

    level: int
    broken: N.Expr = N.FALSE
    skipped: N.Expr = N.FALSE
    # the conditions writes inside it were made under (a write is select(mask, old, new))
    masks: set = dataclasses.field(default_factory=set)
    # what the test of its condition found of each node, kept across its iterations: each
    # iteration's condition reaches back through all of them, and from scratch the unrolling
    # of N iterations was quadratic in N (a while loop refused after 1024: 24 s)
    seen: "_Seen" = dataclasses.field(default_factory=lambda: _Seen())

    def stopped(self) -> N.Expr:
        return make_op("or", (self.broken, self.skipped), "bool")


class _Frame:
    """State of one function activation: its return value, its done condition, the
    callers' (``outer``: where a caller has returned, this call's writes do nothing), the
    parameters whose final value the caller reads (out and inout) and its running loops."""

    def __init__(self, outer: N.Expr = N.FALSE, escaping: frozenset = frozenset()):
        self.ret: N.Expr | None = None
        self.done: N.Expr = N.FALSE
        self.outer, self.escaping = outer, escaping
        self.loops: list[_Loop] = []

    def copy(self):
        other = _Frame(self.outer, self.escaping)
        other.ret, other.done = self.ret, self.done
        other.loops = [dataclasses.replace(loop) for loop in self.loops]
        return other

    def dead(self) -> N.Expr:
        """Where this call, or a caller, has returned, or a loop has stopped."""
        return self.stopped_since(0, make_op("or", (self.outer, self.done), "bool"))

    def stopped_since(self, level: int, also: N.Expr = N.FALSE) -> N.Expr:
        """Where a write to a variable of scope ``level`` does nothing: a loop begun inside
        that scope has stopped (and ``also``)."""
        for loop in self.loops:
            if loop.level > level:
                also = make_op("or", (also, loop.stopped()), "bool")
        return also


def uniform_node(name: str, ty: str, value: tuple) -> N.Expr:
    """A uniform's IR: its value components (the type's own kind of number)."""
    kind = "float" if T.is_float(ty) else ty
    return N.Uniform(name, ty, tuple(NP_TYPES[kind](v).item() for v in value))


def constant_value(e: N.Expr) -> tuple | None:
    """The components of a constant IR value (folded scalars, vectors built of them)."""
    if isinstance(e, N.Const):
        return (e.value,)
    if isinstance(e, N.Uniform):
        return None
    if isinstance(e, N.Construct):
        parts = [constant_value(a) for a in e.args]
        if any(p is None for p in parts):
            return None
        flat = tuple(v for p in parts if p is not None for v in p)  # (none is None here)
        n = T.size(e.ty)
        flat = flat * n if len(flat) == 1 else flat[:n]
        kind = "float" if T.is_float(e.ty) else e.ty
        return tuple(NP_TYPES[kind](v).item() for v in flat)
    if isinstance(e, N.Swizzle):
        base = constant_value(e.base)
        return None if base is None else tuple(base[i] for i in e.indices)
    return None


class _TooManySteps(UnsupportedError):
    pass


class Elaborator:
    def __init__(self, shader: CheckedShader, inputs: dict[str, N.Expr] | None = None,
                 unroll: int = UNROLL_LIMITS[0]):
        self.shader = shader
        self.unroll = unroll  # counted loops of more iterations stay loops
        self.owners = 0  # loops kept so far (each one's LoopVar owner)
        self.alive: list = []  # what kept loops' trial runs made (their ids are in masks)
        self.steps = 0
        self.loops: dict = {}  # id(for) -> (for, iterations unrolled over every call)
        self.frames: list[_Frame] = []
        self.globals: dict[str, N.Expr] = {}  # the constants
        for decl in shader.constants:
            self.globals[decl.name] = self.expr(decl.init, [self.globals])
        self.inputs = inputs

    def input(self, name: str, ty: str) -> N.Expr:
        return self.inputs[name] if self.inputs else N.Input(name, ty)

    def initial_globals(self) -> dict[str, agg.Value]:
        """The outermost scope at the entry: constants, uniforms, and every variable's
        initial value, in declaration order."""
        env0: dict[str, agg.Value] = dict(self.globals)
        for g in self.shader.variables:
            if T.is_sampler(g.ty):
                continue  # no use of one type-checks
            if g.storage == "uniform":
                binding = self.shader.bindings.get(g.name)
                if binding is None:
                    raise UnsupportedError(f"uniform {g.name!r} has no value", g.span)
                kind, what = binding
                env0[g.name] = self.input(what, g.ty) if kind == "input" else uniform_node(
                    g.name, g.ty, what)
            elif g.init is not None:
                env0[g.name] = self.expr(g.init, [env0])
            else:
                env0[g.name] = agg.zero(g.ty, _zero)
        return env0

    def run(self) -> N.Expr:
        fn = self.shader.entry
        args = [self.input(p.name, p.type_name) for p in fn.params]
        return self.call(fn, args, self.initial_globals())[0]

    def call(self, fn: ast.Function, args, env0: dict, outer: N.Expr = N.FALSE):
        """Run ``fn``'s body on ``args`` with the globals ``env0`` (changed in place); its
        return value and its parameters' final values."""
        frame = _Frame(outer, frozenset(p.name for p in fn.params if p.writes))
        params = {p.name: a for p, a in zip(fn.params, args)}
        self.frames.append(frame)
        try:
            self.stmt(fn.body, [env0, params], frame)
        finally:
            self.frames.pop()
        return frame.ret, params

    def assign(self, name: str, fields: str, value, env, frame: _Frame, op: str = "=",
               path: tuple = (), ty: str | None = None):
        """Write ``name[path...].fields op= value``; ``ty``: the type of what is written to
        (needed for compound assignment to matrices)."""
        scope = next(d for d in reversed(env) if name in d)
        whole = scope[name]
        chain = [whole]
        for i in path:
            chain.append(agg.index(chain[-1], i))
        old = chain[-1]
        if fields:
            idx = T.swizzle_indices(fields)
            if idx is None:  # (the type checker rejects it)
                raise AssertionError(f"invalid swizzle .{fields}")
            target = agg.swizzle(old, idx)
            if op != "=":
                value = self.arith(op[:-1], target, value)
            new = _assign_components(old, idx, value)
        else:
            new = value if op == "=" else self.arith(op[:-1], old, value, ty)
        for i, parent in reversed(list(zip(path, chain))):
            new = agg.replace(parent, i, new)
        if scope is env[0] or (len(env) > 1 and scope is env[1] and name in frame.escaping):
            dead = frame.dead()
        else:
            dead = frame.stopped_since(next(k for k, d in enumerate(env) if d is scope))
        if dead != N.FALSE:
            new = agg.select(dead, whole, new)
            for loop in frame.loops:
                loop.masks.add(id(dead))
        scope[name] = new

    # statements mutate ``env`` (a list of scopes) and ``frame``
    def stmt(self, s, env, frame):
        if is_const(frame.done) and frame.done.value:
            return  # every path has returned: the rest is dead code
        if frame.loops and is_const(frame.loops[-1].stopped()) and frame.loops[-1].stopped().value:
            return  # every path has left the loop or its iteration
        self.steps += 1
        self.frames[-1] = frame  # the calls in this statement's expressions run from here
        if self.steps > MAX_STEPS:
            raise _TooManySteps(f"the shader runs more than {MAX_STEPS} statements once loops "
                                   "are unrolled and functions inlined", s.span)
        getattr(self, "stmt_" + type(s).__name__)(s, env, frame)

    def stmt_Block(self, s, env, frame):
        env.append({})
        for x in s.body:
            self.stmt(x, env, frame)
        env.pop()

    def stmt_Declare(self, s, env, frame):
        env[-1][s.name] = self.expr(s.init, env) if s.init is not None else agg.zero(
            s.type_name, _zero)

    def stmt_Assign(self, s, env, frame):
        path = tuple(i if isinstance(i, str) else self.expr(i, env) for i in s.path)
        target = self.target_type(s.name, env, path)
        self.assign(s.name, s.fields, self.expr(s.value, env), env, frame, s.op, path, target)

    def target_type(self, name: str, env, path) -> str:
        value = next(d[name] for d in reversed(env) if name in d)
        for i in path:
            value = agg.index(value, i)
        return value.ty

    def stmt_ExprStmt(self, s, env, frame):
        self.expr(s.expr, env)  # only a call that writes variables has an effect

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
                env[level][name] = agg.select(cond, da[name], db[name])
        frame.ret = _merge_ret(cond, fr_a, fr_b)
        frame.done = make_select(cond, fr_a.done, fr_b.done)
        for loop, a, b in zip(frame.loops, fr_a.loops, fr_b.loops):
            loop.broken = make_select(cond, a.broken, b.broken)
            loop.skipped = make_select(cond, a.skipped, b.skipped)

    def stmt_For(self, s, env, frame):
        # (the type checker keeps only counted for loops: their init declares the counter)
        counter = cast(ast.Declare, s.init.body[0] if isinstance(s.init, ast.Block) else s.init)
        if len(s.counter_values) > self.unroll and self.kept_loop(s, counter, env, frame):
            return
        stmt, done = self.loops.get(id(s), (s, 0))  # by identity: equal loops are distinct
        self.loops[id(s)] = (stmt, done + len(s.counter_values))
        loop = _Loop(len(env))
        frame.loops.append(loop)
        try:
            for value in s.counter_values:
                if is_const(loop.broken) and loop.broken.value:
                    break  # every pixel has broken out
                env.append({counter.name: const(value, counter.type_name)})
                self.stmt(s.body, env, frame)
                env.pop()
                loop.skipped = N.FALSE
        finally:
            frame.loops.pop()

    def kept_loop(self, s: ast.For, counter: ast.Declare, env, frame: _Frame) -> bool:
        """``s`` as one :class:`N.Loop` (clbl.ir.loops) rather than unrolled: its body runs on
        placeholders of what it writes (the variables of the scopes around it, and the function's
        return), found by running it again until no new one shows (a write under a condition
        the previous run folded away).  False where the body cannot stay a loop (it takes a
        screen derivative, or elaborates only with constant values): it then unrolls."""
        self.owners += 1
        owner = self.owners
        written: list[tuple[int, str]] = []
        returns, ret_ty = False, None
        try:
            for _ in range(len(env) * 64 + 64):  # each run adds a variable, or it is the last
                trial, fr = [dict(d) for d in env], frame.copy()
                holders: list[N.Expr] = []
                for level, name in written:
                    trial[level][name] = _hold(trial[level][name], owner, holders)
                if returns:
                    fr.done = _hold(frame.done, owner, holders)
                    if ret_ty is not None:
                        fr.ret = _hold(frame.ret if frame.ret is not None else agg.zero(
                            ret_ty, _zero), owner, holders)
                count = N.LoopVar(owner, len(holders), counter.type_name)
                holders.append(count)
                start, start_done = [dict(d) for d in trial], fr.done
                loop = _Loop(len(trial))
                fr.loops.append(loop)
                trial.append({counter.name: count})
                self.stmt(s.body, trial, fr)
                fr.loops.pop()
                self.stmt(s.step, trial, fr)  # (where the body continued too)
                step = trial.pop()[counter.name]
                self.frames[-1] = frame
                self.alive.append((trial, fr, loop))
                new = [(level, name) for level, d in enumerate(trial) for name, v in d.items()
                       if name in start[level] and v is not start[level][name]
                       and (level, name) not in written]
                more = not returns and fr.done is not start_done
                more_ret = fr.ret is not None and ret_ty is None and (
                    frame.ret is None or fr.ret is not frame.ret)
                if not new and not more and not more_ret:
                    break
                written += new
                returns = returns or more or more_ret
                if more_ret:
                    ret_ty = fr.ret.ty
        except UnsupportedError:
            self.frames[-1] = frame
            return False
        if not written and not returns:
            return True  # nothing the loop computes outlives it
        init = [x for level, name in written for x in _leaves(env[level][name])]
        nxt = [x for level, name in written for x in _leaves(trial[level][name])]
        stop = loop.broken
        if returns:
            init.append(frame.done)
            nxt.append(fr.done)
            stop = make_op("or", (stop, fr.done), "bool")
            if ret_ty is not None:
                init += _leaves(frame.ret if frame.ret is not None else agg.zero(ret_ty, _zero))
                nxt += _leaves(fr.ret)
        init.append(const(s.counter_values[0], counter.type_name))
        nxt.append(step)
        if any(isinstance(e, N.ScreenDerivative) for e in loops.walk_many(nxt + [stop])):
            return False
        node = loops.close(owner, init, nxt, stop, len(s.counter_values), s.span)
        outs = iter([N.LoopOut(node, i, x.ty) for i, x in enumerate(init)])
        for level, name in written:
            env[level][name] = _rebuild(env[level][name], outs)
        if returns:
            frame.done = next(outs)
            if ret_ty is not None:
                frame.ret = _rebuild(frame.ret if frame.ret is not None else agg.zero(
                    ret_ty, _zero), outs)
        return True

    def stmt_While(self, s, env, frame):
        """Unrolled while the condition can hold for some pixel: a pixel where it is false has
        broken out; the unrolling ends where it is false everywhere (a constant, once the
        loop's own counters fold), or fails past MAX_ITERATIONS."""
        loop = _Loop(len(env))
        frame.loops.append(loop)
        stmt, done = self.loops.get(id(s), (s, 0))
        try:
            for it in range(MAX_ITERATIONS + 1):
                if not s.do or it > 0:
                    cond = self.expr(s.cond, env)
                    loop.broken = make_op("or", (loop.broken, make_op("not", (cond,), "bool")),
                                          "bool")
                    # where the loop still runs, its writes took their new values: the
                    # condition there (a counter's, once it folds) may be false everywhere
                    seen = loop.seen.under(loop.masks)
                    running = _frame_value(
                        _assuming_running(cond, loop.masks, seen.running, seen.keep), seen)
                    if is_const(running) and not running.value or _never(running, seen):
                        break
                if is_const(loop.broken) and loop.broken.value or is_const(
                        frame.done) and frame.done.value:
                    break
                if it == MAX_ITERATIONS:
                    raise UnsupportedError(
                        f"this {_loop_word(s)} loop is not over after "
                        f"{MAX_ITERATIONS} iterations for every pixel (clbl unrolls loops: give "
                        "it a counter with a constant bound, e.g. && i < 64)", s.span)
                env.append({})
                self.stmt(s.body, env, frame)
                env.pop()
                loop.skipped = N.FALSE
                if s.step is not None:  # a for loop's step: also where the body continued
                    env.append({})
                    self.stmt(s.step, env, frame)
                    env.pop()
                done += 1
        except RecursionError:
            raise UnsupportedError(
                f"this {_loop_word(s)} loop unrolls deeper than clbl can follow "
                f"({done} iterations, not over for every pixel): give it a counter with a "
                "constant bound, e.g. && i < 64", s.span) from None
        finally:
            frame.loops.pop()
            self.loops[id(s)] = (stmt, done)

    def stmt_Break(self, s, env, frame):
        frame.loops[-1].broken = N.TRUE

    def stmt_Continue(self, s, env, frame):
        frame.loops[-1].skipped = N.TRUE

    def stmt_Return(self, s, env, frame):
        if s.value is not None:
            value = self.expr(s.value, env)
            frame.ret = value if frame.ret is None else agg.select(frame.done, frame.ret, value)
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
        if isinstance(x, agg.Agg):
            return agg.unary(_UNOPS[e.op], x)
        return self.componentwise(_UNOPS[e.op], (x,), e.ty, None, e.span)

    def expr_Binary(self, e, env):
        a, b = self.expr(e.left, env), self.expr(e.right, env)
        if e.op in ("==", "!=") and (isinstance(a, agg.Agg) or isinstance(b, agg.Agg) or
                                     T.size(e.left.ty) > 1 or T.size(e.right.ty) > 1):
            same = agg.equal(a, b)
            return same if e.op == "==" else make_op("not", (same,), "bool")
        if T.is_matrix(e.left.ty) or T.is_matrix(e.right.ty):
            return agg.arith(e.op, a, b, e.ty)
        if isinstance(a, agg.Agg) or isinstance(b, agg.Agg):  # int, uint and bool vectors
            return agg.componentwise(_BINOPS[e.op], a, b, e.ty)
        return self.componentwise(_BINOPS[e.op], (a, b), e.ty, e.site, e.span)

    def expr_Conditional(self, e, env):
        return agg.select(self.expr(e.cond, env), self.expr(e.then, env),
                          self.expr(e.otherwise, env))

    def expr_AssignExpr(self, e, env):
        self.stmt_Assign(e.stmt, env, self.frames[-1] if self.frames else _Frame())
        return self.expr(e.read, env)

    def expr_Index(self, e, env):
        return agg.index(self.expr(e.base, env), self.expr(e.index, env))

    def expr_Member(self, e, env):
        return agg.index(self.expr(e.base, env), e.name)

    def expr_Swizzle(self, e, env):
        idx = T.swizzle_indices(e.fields)
        if idx is None:  # (the type checker rejects it)
            raise AssertionError(f"invalid swizzle .{e.fields}")
        return agg.swizzle(self.expr(e.base, env), idx)

    def expr_Construct(self, e, env):
        args = tuple(self.expr(a, env) for a in e.args)
        if e.type_name in T.SCALARS:
            return make_convert(args[0], e.type_name)
        if T.is_array(e.type_name) or T.is_struct(e.type_name):
            return agg.Agg(e.type_name, args)
        if T.is_matrix(e.type_name):
            return agg.construct(e.type_name, list(args))
        if T.is_bvec(e.type_name) or T.is_ivec(e.type_name):
            return agg.vector(e.type_name, list(args))
        if any(isinstance(a, agg.Agg) for a in args):  # vec3(b) of a bvec: 1.0 where true
            args = tuple(make_convert(x, "float") for x in agg.components(list(args)))
        return N.Construct(e.type_name, args)

    def expr_Call(self, e, env):
        fn = self.shader.functions.get(e.name)
        if e.name in bi.EXPANDED:
            return expand.call(e.name, [self.expr(a, env) for a in e.args], e.ty, e.site)
        if e.name in ("dFdx", "dFdy", "fwidth"):
            return _screen_derivative(e.name, self.expr(e.args[0], env))
        if fn is None:
            args: tuple[agg.Value, ...] = tuple(self.expr(a, env) for a in e.args)
            if e.name == "mix" and e.args[2].ty in ("bool", *map(T.bvec_of, (2, 3, 4))):
                x, y, pick = (agg.components([a]) for a in args)
                parts = [make_select(c, b, a) for a, b, c in zip(x, y, pick)]
                return parts[0] if len(parts) == 1 else N.Construct(e.ty, tuple(parts))
            if T.is_integer(e.ty) and T.size(e.ty) > 1:  # abs(ivec2): componentwise
                comps = [agg.components([a]) for a in args]
                kind = T.scalar_kind(e.ty)
                return agg.Agg(e.ty, tuple(
                    make_call(e.name, tuple(p[i % len(p)] for p in comps), kind, e.site, e.span)
                    for i in range(T.size(e.ty))))
            return make_call(e.name, args, e.ty, e.site, e.span)
        args = tuple(agg.zero(p.type_name, _zero) if p.qualifier == "out" else self.expr(a, env)
                     for a, p in zip(e.args, fn.params))
        caller = self.frames[-1] if self.frames else _Frame()  # (a global's initializer)
        ret, finals = self.call(fn, args, env[0], caller.dead())
        for param, name, path, fields in ast.written_arguments(e.args, fn.params):
            self.assign(name, fields, finals[param], env, caller,
                        path=tuple(i if isinstance(i, str) else self.expr(i, env) for i in path))
        return ret

    def arith(self, op, a, b, ty: str | None = None):
        """``a op b`` of a compound assignment (its result is stored in ``a``: type ``ty``)."""
        ty = ty if ty is not None else a.ty
        if T.is_matrix(ty) or isinstance(b, agg.Agg) and T.is_matrix(b.ty):
            return agg.arith(op, a, b, ty)
        if isinstance(a, agg.Agg) or isinstance(b, agg.Agg):
            return agg.componentwise(_BINOPS[op], a, b, ty)
        ty = a.ty if T.size(a.ty) >= T.size(b.ty) else b.ty
        if a.ty == "int" and b.ty == "int":
            ty = "int"
        return self.componentwise(_BINOPS[op], (a, b), ty)

    def componentwise(self, op, args, ty, site=None, span=None):
        return make_op(op, args, ty, site, span)


def _hold(value, owner, holders: list):
    """A placeholder of ``value``'s shape: a LoopVar per IR leaf, numbered on in ``holders``."""
    if isinstance(value, agg.Agg):
        return agg.Agg(value.ty, tuple(_hold(p, owner, holders) for p in value.parts))
    leaf = N.LoopVar(owner, len(holders), value.ty)
    holders.append(leaf)
    return leaf


def _leaves(value) -> list[N.Expr]:
    if isinstance(value, agg.Agg):
        return [x for p in value.parts for x in _leaves(p)]
    return [value]


def _rebuild(template, leaves):
    """``template``'s shape with the next IR values of the iterator ``leaves``."""
    if isinstance(template, agg.Agg):
        return agg.Agg(template.ty, tuple(_rebuild(p, leaves) for p in template.parts))
    return next(leaves)


def _loop_word(s: ast.While) -> str:
    return "for" if s.step is not None else "do-while" if s.do else "while"


@dataclasses.dataclass
class _Seen:
    """A loop's memos of the test of its condition, by node id (the nodes kept, so no id is
    reused while remembered): ``running``, :func:`_assuming_running`'s (valid while no node it
    entered became a mask); ``possible``, :func:`_possible`'s; ``reads``, :func:`_reads`'."""

    running: dict = dataclasses.field(default_factory=dict)
    possible: dict = dataclasses.field(default_factory=dict)
    reads: dict = dataclasses.field(default_factory=dict)
    masks: frozenset = frozenset()
    keep: list = dataclasses.field(default_factory=list)

    def under(self, masks: set) -> "_Seen":
        """These memos for the loop's masks now: ``running`` is forgotten where a new mask is
        a node it entered as a condition of a select (it took that select as a plain one)."""
        new = masks - self.masks
        if any(m in self.running for m in new):
            self.running = {}
        self.masks = frozenset(masks)
        return self


def _reads(e: N.Expr, memo: dict, keep: list) -> int:
    """What ``e`` reads: READS_PIXEL (a scene input, a parameter, a loop's placeholder) and
    READS_UNIFORM bits, remembered in ``memo`` by id (``keep`` holds the nodes)."""
    if id(e) in memo:
        return memo[id(e)]
    for x in walk(e, memo):  # (children first; what memo holds is not entered)
        bits = (READS_PIXEL if isinstance(x, (N.Input, N.Param, N.LoopVar)) else
                READS_UNIFORM if isinstance(x, N.Uniform) else 0)
        for k in x.children():
            bits |= memo[id(k)]
        memo[id(x)] = bits
        keep.append(x)
    return memo[id(e)]


READS_PIXEL, READS_UNIFORM = 1, 2


def _frame_value(e: N.Expr, seen: _Seen | None = None) -> N.Expr:
    """``e`` as a constant where it reads uniforms and constants alone (a loop bound a uniform
    gives: the loop unrolls at the uniform's value), else ``e`` (``seen``: a loop's memos)."""
    if is_const(e) or T.size(e.ty) != 1:
        return e
    seen = seen or _Seen()
    if _reads(e, seen.reads, seen.keep) != READS_UNIFORM:
        return e
    from clbl.ir.evaluate import evaluate_ir

    value = evaluate_ir(e, {"uv": np.zeros((1, 2), np.float32)})
    return const(value.reshape(-1)[0].item(), e.ty)


def _never(e: N.Expr, seen: _Seen | None = None) -> bool:
    """Whether the bool ``e`` is false for every pixel although it is no constant: each value
    it can take, over the constants its selects choose among, is false (a counter the body
    steps on some pixels only, ``if (..) i++``, is one of a few constants, each past the
    bound)."""
    seen = seen or _Seen()
    values = _possible(e, seen.possible, keep=seen.keep)
    return values is not None and not any(v.value for v in values)


def _possible(e: N.Expr, memo: dict, cap: int = 64, keep: list | None = None
              ) -> frozenset | None:
    """The constants ``e`` can be (at most ``cap``), or None where it reads anything else
    (``memo`` by id; ``keep``, where given, holds the nodes it remembers)."""
    if id(e) in memo:
        return memo[id(e)]
    out: frozenset | None = None
    if is_const(e):
        out = frozenset([e])
    elif isinstance(e, N.Select):
        a, b = _possible(e.then, memo, cap, keep), _possible(e.otherwise, memo, cap, keep)
        out = None if a is None or b is None or len(a | b) > cap else a | b
    elif isinstance(e, N.Op) or isinstance(e, N.Construct) and not T.is_vector(e.ty):
        parts = [_possible(x, memo, cap, keep) for x in e.children()]
        known = [p for p in parts if p is not None]
        if len(known) == len(parts) and np.prod([len(p) for p in known]) <= cap:
            made = [make_op(e.op, combo, e.ty) if isinstance(e, N.Op) else
                    make_convert(combo[0], e.ty) for combo in itertools.product(*known)]
            out = frozenset(made) if all(map(is_const, made)) else None
    memo[id(e)] = out
    if keep is not None:
        keep.append(e)
    return out


def _zero(ty: str) -> N.Expr:
    if T.is_sampler(ty):
        return N.FALSE  # never read
    if T.is_vector(ty):
        return N.Construct(ty, (const(0.0, "float"),))
    return const(0, ty) if ty != "bool" else N.FALSE


def _assign_components(old, idx, value):
    """``old`` with components ``idx`` replaced by ``value``'s (swizzle assignment)."""
    if isinstance(old, agg.Agg):  # a bool vector
        new = list(old.parts)
        for k, i in enumerate(idx):
            new[i] = agg.swizzle(value, (k,)) if T.size(value.ty) > 1 else value
        return agg.Agg(old.ty, tuple(new))
    n = T.size(old.ty)
    parts = []
    for i in range(n):
        if i in idx:
            k = idx.index(i)
            parts.append(value if T.size(value.ty) == 1 else make_swizzle(value, (k,)))
        else:
            parts.append(make_swizzle(old, (i,)))
    return N.Construct(old.ty, tuple(parts))


def _assuming_running(e: N.Expr, masks: set, memo: dict, keep: list | None = None) -> N.Expr:
    """``e`` on the pixels where a loop still runs: a write's select on one of its ``masks``
    (ids) is its new value there; folded again, as elaboration folds.  Iterative: the
    condition of a loop's 300th iteration reaches back through all of them (``memo`` by id,
    kept across a loop's iterations; ``keep``, where given, holds the nodes it remembers)."""

    def kids(x):
        if isinstance(x, N.Select):
            return (x.otherwise,) if id(x.cond) in masks else (x.cond, x.then, x.otherwise)
        if isinstance(x, (N.Op, N.Call)) or (isinstance(x, N.Construct) and len(x.args) == 1
                                             and not T.is_vector(x.ty)):
            return x.args
        return ()

    stack = [(e, False)]
    while stack:
        x, ready = stack.pop()
        if id(x) in memo:
            continue
        below = kids(x)
        if not ready and below:
            stack.append((x, True))
            stack.extend((k, False) for k in below if id(k) not in memo)
            continue
        new = [memo[id(k)] for k in below]
        if isinstance(x, N.Select):
            out = new[0] if len(new) == 1 else make_select(*new)
        elif isinstance(x, N.Op):
            out = make_op(x.op, tuple(new), x.ty)
        elif isinstance(x, N.Call):
            out = make_call(x.fn, tuple(new), x.ty)
        elif below:
            out = make_convert(new[0], x.ty)
        else:
            out = x
        memo[id(x)] = out
        if keep is not None:
            keep.append(x)
    return memo[id(e)]


def _screen_derivative(fn: str, x: N.Expr) -> N.Expr:
    """dFdx, dFdy as IR nodes clbl.shader resolves; fwidth = |dFdx| + |dFdy|, as GLSL has it."""
    if fn != "fwidth":
        return N.ScreenDerivative(x, "x" if fn == "dFdx" else "y", x.ty)
    dx, dy = (make_call("abs", (N.ScreenDerivative(x, axis, x.ty),), x.ty) for axis in "xy")
    return make_op("add", (dx, dy), x.ty)


def _merge_ret(cond, fr_a: _Frame, fr_b: _Frame):
    if fr_a.ret is None:
        return fr_b.ret
    if fr_b.ret is None:
        return fr_a.ret
    return agg.select(cond, fr_a.ret, fr_b.ret)


@deep_stack
def elaborate(shader: CheckedShader, inputs: dict[str, N.Expr] | None = None) -> N.Expr:
    """The IR expression computing ``shader``'s output from its scene inputs: loops over
    UNROLL_LIMITS[0] iterations stay loops, and where the rest unrolls to more than MAX_NODES
    nodes (or MAX_STEPS statements), loops over UNROLL_LIMITS[1] do too."""
    for attempt, limit in enumerate(UNROLL_LIMITS):
        last = attempt == len(UNROLL_LIMITS) - 1
        elaborator = Elaborator(shader, inputs, limit)
        try:
            root = elaborator.run()
        except RecursionError:
            raise too_deep(shader.filename, shader.program.source) from None
        except _TooManySteps:
            if last:
                raise
            continue
        nodes = len(loops.walk_all(root))
        if nodes <= MAX_NODES:
            return root
        if last:
            unrolled = sorted(elaborator.loops.values(), key=lambda loop: -loop[1])
            where = (f"; this loop unrolls to {unrolled[0][1]} iterations in all"
                     if unrolled else "")
            raise UnsupportedError(
                f"the shader is {nodes} IR nodes once loops are unrolled and functions inlined "
                f"(at most {MAX_NODES}: compiling and searching more takes minutes){where}",
                unrolled[0][0].span if unrolled else shader.entry.span)
    raise AssertionError("unreachable")


def candidate_sites(root: N.Expr) -> set[int]:
    """Sites of band-limiting candidates that survive elaboration (not folded away)."""
    return {e.site for e in walk(root) if getattr(e, "site", None) is not None}
