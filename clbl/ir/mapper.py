"""Traversal of the IR DAG: a memoized mapper dispatching on ``map_<Node>``.

Every pass is a subclass.  Results are memoized by node *identity* so a DAG
with shared subtrees is visited once per distinct node, which keeps passes
linear in the DAG size (a test checks this on a 64-level shared DAG).  The
identity mapper returns the same object when nothing below changed.
"""

from __future__ import annotations

import dataclasses

from clbl.ir import nodes as N


class Mapper:
    """Memoized dispatch on the node class name."""

    def __init__(self):
        self._memo: dict[int, object] = {}
        self._keep: list = []  # keep keys alive so ids are not reused
        self._filling = False

    def __call__(self, expr: N.Expr):
        key = id(expr)
        if key in self._memo:
            return self._memo[key]
        if not self._filling:
            # Outermost call: map the DAG bottom-up, so the recursive calls the
            # map_ methods make find their children memoized and the Python
            # stack stays shallow however deep the DAG is.
            self._filling = True
            try:
                # (the memoized part is not walked again: a mapper called on many nodes
                # of one large DAG, such as Keys, would be quadratic)
                for node in walk(expr, self._memo):
                    if id(node) not in self._memo:
                        self._dispatch(node)
            finally:
                self._filling = False
            return self._memo[key]
        return self._dispatch(expr)

    def _dispatch(self, expr):
        result = getattr(self, "map_" + type(expr).__name__)(expr)
        self._memo[id(expr)] = result
        self._keep.append(expr)
        return result


class IdentityMapper(Mapper):
    """Rebuilds nodes whose children changed; returns the same object otherwise."""

    def map_Const(self, e):
        return e

    def map_Input(self, e):
        return e

    def map_Uniform(self, e):
        return e

    def map_Param(self, e):
        return e

    def map_BLCall(self, e):
        return self._rebuild(e, args=self._tuple(e.args))

    def _rebuild(self, e, **fields):
        new = {k: v for k, v in fields.items() if getattr(e, k) is not v}
        return dataclasses.replace(e, **new) if new else e

    def map_Op(self, e):
        return self._rebuild(e, args=self._tuple(e.args))

    def map_Call(self, e):
        return self._rebuild(e, args=self._tuple(e.args))

    def map_Select(self, e):
        return self._rebuild(e, cond=self(e.cond), then=self(e.then), otherwise=self(e.otherwise))

    def map_ScreenDerivative(self, e):
        return self._rebuild(e, arg=self(e.arg))

    def map_Swizzle(self, e):
        return self._rebuild(e, base=self(e.base))

    def map_Construct(self, e):
        return self._rebuild(e, args=self._tuple(e.args))

    def map_Piecewise(self, e):
        return self._rebuild(e, atoms=self._tuple(e.atoms), body=self(e.body))

    def map_LoopVar(self, e):
        return e

    def map_Loop(self, e):  # the body is the loop's own (clbl.ir.loops): its arguments change
        return self._rebuild(e, args=self._tuple(e.args))

    def map_LoopOut(self, e):
        return self._rebuild(e, loop=self(e.loop))

    def map_Guard(self, e):
        return self._rebuild(e, value=self(e.value), fallback=self(e.fallback),
                             cond=None if e.cond is None else self(e.cond))

    def _tuple(self, items):
        mapped = tuple(self(x) for x in items)
        return items if all(a is b for a, b in zip(mapped, items)) else mapped


def walk(root: N.Expr, done=(), fallbacks=None):
    """Every distinct node of the DAG once, children before parents (iterative); nodes whose
    id is in ``done`` (a mapper's memo) are neither listed nor entered.  ``fallbacks``: a
    predicate on a Guard, whether its fallback (no child) is entered too."""
    seen: set[int] = set()
    order: list[N.Expr] = []
    stack = [(root, False)]
    push, pop, add, out = stack.append, stack.pop, seen.add, order.append  # (a hot loop)
    while stack:
        e, expanded = pop()
        if expanded:
            out(e)
            continue
        key = id(e)
        if key in seen:
            continue
        add(key)
        push((e, True))
        kids = e.children()
        if fallbacks is not None and isinstance(e, N.Guard) and fallbacks(e):
            kids = (*kids, e.fallback)
        for c in reversed(kids):
            key = id(c)
            if key not in seen and key not in done:
                push((c, False))
    return order


def every_guard(e: N.Guard) -> bool:
    """walk(fallbacks=every_guard): what the printed code may compute, each guard's fallback
    too (the inputs and uniforms a kernel takes)."""
    return True


def lazy_sides(e: N.Guard) -> bool:
    """walk(fallbacks=lazy_sides): the sides of lazy selects too, not the fallback of a
    band-limited shader to itself (which runs only where a pixel is not finite)."""
    return e.cond is not None


def input_names(root: N.Expr) -> set[str]:
    """The names of the scene inputs ``root`` reads (uv, sigma, position, ...)."""
    return {e.name for e in walk(root, fallbacks=every_guard) if isinstance(e, N.Input)}


def with_children(e: N.Expr, kids: list) -> N.Expr:
    """``e`` with ``kids`` for its children (in ``children()`` order; the same object where
    none changed)."""
    old = e.children()
    if all(a is b for a, b in zip(old, kids)):
        return e
    if isinstance(e, N.Select):
        return dataclasses.replace(e, cond=kids[0], then=kids[1], otherwise=kids[2])
    if isinstance(e, N.Swizzle):
        return dataclasses.replace(e, base=kids[0])
    if isinstance(e, N.Piecewise):
        return dataclasses.replace(e, atoms=tuple(kids[:-1]), body=kids[-1])
    if isinstance(e, N.LoopOut):
        return dataclasses.replace(e, loop=kids[0])
    if isinstance(e, N.Guard):
        return dataclasses.replace(e, value=kids[0], cond=kids[1] if len(kids) > 1 else None)
    return dataclasses.replace(e, args=tuple(kids))


def reachable(root: N.Expr, follow) -> list[N.Expr]:
    """Every node reached from ``root`` going from each node to ``follow(node)`` (a subset of
    its children: the atoms of a recognized subprogram, not its body), each once."""
    out, stack, seen = [], [root], set()
    while stack:
        e = stack.pop()
        if id(e) in seen:
            continue
        seen.add(id(e))
        out.append(e)
        stack.extend(follow(e))
    return out


def depending(root: N.Expr, leaf) -> set[int]:
    """Ids of the nodes of ``root`` with a leaf ``leaf(node)`` is true of below (or at) them."""
    found: set[int] = set()
    for e in walk(root):
        if leaf(e) or any(id(c) in found for c in e.children()):
            found.add(id(e))
    return found


def uniforms_of(root: N.Expr) -> list[N.Uniform]:
    """The uniforms ``root`` reads, by name."""
    found = {e.name: e for e in walk(root, fallbacks=every_guard) if isinstance(e, N.Uniform)}
    return [found[name] for name in sorted(found)]


def use_counts(root: N.Expr) -> dict[int, int]:
    """How many parents reference each node (by identity)."""
    counts: dict[int, int] = {}
    for e in walk(root):
        for c in e.children():
            counts[id(c)] = counts.get(id(c), 0) + 1
    return counts
