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


def _reaches(roots, targets: set[int]) -> bool:
    """Whether a node of ``targets`` (ids) is below ``roots``."""
    return any(id(e) in targets for e in walk_many(roots))


def _small(e: N.Expr, limit: int = 8) -> bool:
    return len(walk(e)) <= limit


def _fused(members: list[N.Loop]) -> tuple[N.Loop, list[list[int]]]:
    """One loop doing the work of ``members`` (independent loops of one count and one constant
    stop), and per member the fused index of each of its states.  Invariants the members share
    (the same outer node) are one argument; a state that starts as an earlier one does and
    updates alike (each member's counter) is that state."""
    owner = ("fused",) + tuple(m.owner for m in members)
    slots: dict[int, int] = {}  # id(outer argument) -> invariant slot
    outer: list[N.Expr] = []
    far = 1 << 30  # provisional indices: states as they come, invariants from far
    provisional, base = [], 0
    for m in members:
        for arg in m.args[m.states:]:
            if id(arg) not in slots:
                slots[id(arg)] = len(outer)
                outer.append(arg)
        index = {i: base + i for i in range(m.states)}
        index.update({m.states + j: far + slots[id(arg)]
                      for j, arg in enumerate(m.args[m.states:])})
        provisional.append(renumber(m.next, m.owner, owner, index.__getitem__))
        base += m.states
    inits = [arg for m in members for arg in m.args[:m.states]]
    nexts = [e for body in provisional for e in body]
    same: dict[int, int] = {}  # provisional state -> the earlier state it is
    for b in range(len(inits)):
        for a in range(b):
            if a in same or inits[a] is not inits[b] or not _small(nexts[b]):
                continue
            moved = renumber([nexts[b]], owner, owner, lambda i: a if i == b else i)[0]
            if moved == nexts[a]:
                same[b] = a
                break
    kept = [i for i in range(len(inits)) if i not in same]
    final = {p: n for n, p in enumerate(kept)}
    final.update({b: final[a] for b, a in same.items()})
    states = len(kept)
    bodies = renumber([nexts[i] for i in kept], owner, owner,
                      lambda i: states + (i - far) if i >= far else final[i])
    from clbl.ir.canonical import Intern  # (canonical imports this module's users)

    interner = Intern()  # one table for every body: what the members share becomes one node
    bodies = [interner(b) for b in bodies]
    loop = N.Loop(owner, tuple(inits[i] for i in kept) + tuple(outer), states, tuple(bodies),
                  members[0].stop, members[0].count)
    maps, base = [], 0
    for m in members:
        maps.append([final[base + i] for i in range(m.states)])
        base += m.states
    return loop, maps


def fuse(root: N.Expr, key) -> N.Expr:
    """``root`` with its sibling loops fused: loops of one ``key(loop)`` (None: left alone), one
    count and one constant stop, none reading another's results, become one loop
    (:func:`_fused`).  Their bodies then read one set of placeholders, so what they have in
    common (the subprogram that the local sampling rule samples for each channel of a colour,
    at the same points) is one node once the result is interned, computed once an iteration
    rather than once a loop.  Loops inside loop bodies are left as they are."""
    while True:
        groups: dict = {}
        for e in walk(root):
            if isinstance(e, N.Loop) and isinstance(e.stop, N.Const):
                k = key(e)
                if k is not None:
                    groups.setdefault((k, e.count, e.stop.value), []).append(e)
        batch: list[N.Loop] = []
        for members in groups.values():
            for m in members:  # (children first: a later member may read an earlier one)
                ids = {id(b) for b in batch}
                if not _reaches(m.args, ids):
                    batch.append(m)
            if len(batch) > 1:
                break
            batch = []
        if not batch:
            return root
        loop, maps = _fused(batch)
        where = {id(m): i for i, m in enumerate(batch)}
        memo: dict[int, N.Expr] = {}
        for e in walk(root):
            if isinstance(e, N.LoopOut) and id(e.loop) in where:
                memo[id(e)] = N.LoopOut(loop, maps[where[id(e.loop)]][e.index], e.ty)
            elif id(e) in where:
                memo[id(e)] = e  # (read only through its outputs, which now read the fusion)
            else:
                memo[id(e)] = with_children(e, [memo[id(c)] for c in e.children()])
        root = memo[id(root)]
