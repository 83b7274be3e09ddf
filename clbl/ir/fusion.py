"""Loop fusion (docs/method.md §4.5): independent loops of one kind, count and stop made one
loop, so that what their bodies share is computed once an iteration (the local sampling rule at
several nodes that visit the same points)."""

from __future__ import annotations

from clbl.ir import nodes as N
from clbl.ir.canonical import Intern
from clbl.ir.loops import renumber, walk_many
from clbl.ir.mapper import walk, with_children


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
