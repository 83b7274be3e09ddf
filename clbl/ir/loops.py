"""Loops that stay loops: the IR of a counted loop too long to unroll (docs/language.md).

Elaboration runs such a loop's body once, symbolically, on placeholders of the state it
writes (:class:`clbl.ir.nodes.LoopVar` of the loop's ``owner``), and :func:`close` turns that
body into a :class:`clbl.ir.nodes.Loop`: every maximal part of the body that reads no
placeholder (the values the loop reads but never changes: ``c`` of a Mandelbrot iteration,
the texture coordinate, a uniform) becomes a loop-invariant argument, so the body reads
nothing of the program around it.  Passes over the DAG then see the loop as one node of its
arguments; those that must look inside (evaluation, lowering, differentiation) take the body
as a DAG of its own, with :func:`body_order`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable

from clbl.ir import nodes as N
from clbl.ir.mapper import every_guard, walk, with_children


def body_roots(loop: N.Loop) -> tuple[N.Expr, ...]:
    return loop.next + (loop.stop,)


def walk_many(roots, fallbacks=None) -> list[N.Expr]:
    """Every distinct node below ``roots`` once, children before parents (``fallbacks``: as
    for :func:`clbl.ir.mapper.walk`)."""
    order: list[N.Expr] = []
    seen: set[int] = set()
    for root in roots:
        if id(root) in seen:
            continue
        part = walk(root, seen, fallbacks)
        order.extend(part)
        seen.update(id(x) for x in part)
    return order


def body_order(loop: N.Loop) -> list[N.Expr]:
    """The nodes of ``loop``'s body, children first."""
    return walk_many(body_roots(loop))


def placeholders(loop: N.Loop) -> list[N.LoopVar]:
    """The placeholders of ``loop``'s state and invariants its body reads, those of the lazy
    sides of its guards too (a guard's fallback is no child, and body_order leaves it out)."""
    return [e for e in walk_many(body_roots(loop), fallbacks=every_guard)
            if isinstance(e, N.LoopVar) and e.owner == loop.owner]


def walk_all(root: N.Expr) -> list[N.Expr]:
    """Every node of ``root``, of the bodies of its loops (nested ones too) and of the
    fallbacks of its guards: for the passes that collect what the printed code needs (library
    functions, noise)."""
    out, stack, seen = [], [root], set()
    while stack:
        part = walk_many(stack)
        stack = []
        for e in part:
            if id(e) in seen:
                continue
            seen.add(id(e))
            out.append(e)
            if isinstance(e, N.Loop):
                stack.extend(body_roots(e))
            elif isinstance(e, N.Guard):
                stack.append(e.fallback)
    return out


def kept_loops(root: N.Expr) -> list[tuple]:
    """(span, iterations, how many loop nodes) of each source loop ``root`` keeps as a loop
    (a derived loop aside), in source order."""
    found: dict = {}
    for e in walk_all(root):
        if isinstance(e, N.Loop) and not isinstance(e.owner, tuple) and e.span is not None:
            key = (e.span.line, e.span.column)
            span, count, copies = found.get(key, (e.span, e.count, 0))
            found[key] = (span, count, copies + 1)
    return [found[k] for k in sorted(found)]


def close(owner: Hashable, init: list[N.Expr], next_: list[N.Expr], stop: N.Expr,
          count: int, span=None) -> N.Loop:
    """The loop of ``count`` iterations whose state starts at ``init`` and whose body computes
    ``next_`` and ``stop`` from the placeholders ``LoopVar(owner, i)`` (i < len(init)) and
    from values of the enclosing program, which become its invariant arguments."""
    states = len(init)
    roots = list(next_) + [stop]
    # (a guard's fallback is no child, but a lazy side that reads the state is the body's:
    # the guard then belongs to the body, and so does that side)
    order = walk_many(roots, fallbacks=every_guard)
    dep: set[int] = set()
    for e in order:
        if isinstance(e, N.LoopVar) and e.owner == owner or any(
                id(c) in dep for c in e.children()) or (
                isinstance(e, N.Guard) and id(e.fallback) in dep):
            dep.add(id(e))
    extra: list[N.Expr] = []
    invariant: dict[int, N.Expr] = {}

    def outside(e: N.Expr) -> N.Expr:
        if isinstance(e, N.Const):
            return e
        if id(e) not in invariant:
            invariant[id(e)] = N.LoopVar(owner, states + len(extra), e.ty)
            extra.append(e)
        return invariant[id(e)]

    memo: dict[int, N.Expr] = {}
    for e in order:
        if id(e) in dep and not isinstance(e, N.LoopVar):
            memo[id(e)] = with_children(e, [memo[id(c)] if id(c) in dep else outside(c)
                                            for c in e.children()])
            if isinstance(e, N.Guard) and id(e.fallback) in dep:
                memo[id(e)] = dataclasses.replace(memo[id(e)], fallback=memo[id(e.fallback)])
        elif id(e) in dep:
            memo[id(e)] = e
    body = [memo[id(r)] if id(r) in dep else outside(r) for r in roots]
    return N.Loop(owner, tuple(init) + tuple(extra), states, tuple(body[:-1]), body[-1], count,
                  span=span)


def renumber(exprs, owner: Hashable, new_owner, index) -> list[N.Expr]:
    """``exprs`` (a loop body) with each ``LoopVar(owner, i)`` replaced by
    ``LoopVar(new_owner, index(i))``."""
    memo: dict[int, N.Expr] = {}
    for e in walk_many(exprs):
        if isinstance(e, N.LoopVar) and e.owner == owner:
            memo[id(e)] = N.LoopVar(new_owner, index(e.index), e.ty)
        else:
            memo[id(e)] = with_children(e, [memo[id(c)] for c in e.children()])
    return [memo[id(e)] for e in exprs]

