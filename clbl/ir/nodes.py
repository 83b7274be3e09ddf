"""IR node types: immutable, hashable (cached), shared freely as a DAG.

``site`` marks a band-limiting candidate (the source call site or square it
came from); it is part of identity so two equal calls at different sites stay
distinct nodes.
"""

from __future__ import annotations

from dataclasses import field
from typing import Any, ClassVar

from clbl.lang.ast import node
from clbl.source.errors import Span


class Expr:
    """Base of IR expressions; every node has a value type ``ty``."""

    ty: str
    __dataclass_fields__: ClassVar[dict[str, Any]]  # every node type is a dataclass (@node)

    def children(self) -> tuple["Expr", ...]:
        return ()


class Applied(Expr):
    """A node whose children are its ``args`` (an operator, a call, a constructor)."""

    args: tuple[Expr, ...]

    def children(self) -> tuple[Expr, ...]:
        return self.args


@node
class Const(Expr):
    value: float | int | bool
    ty: str


@node
class Input(Expr):
    """A scene input (uv, position, ...) or an input added by a pass (sigma)."""

    name: str
    ty: str


@node
class Uniform(Expr):
    """A value the same for every pixel of a frame, named as the shader names it
    (``iResolution``, ``u_color``, a Godot uniform): the OpenCL render and the numpy
    evaluators read ``value`` (its components), the exported shaders a uniform of that name.
    It never depends on the pixel, so nothing computed from uniforms alone aliases."""

    name: str
    ty: str
    value: tuple


@node
class Op(Applied):
    """Operators: add sub mul div mod neg lt le gt ge eq ne and or not."""

    op: str
    args: tuple[Expr, ...]
    ty: str
    site: int | None = None
    # where the source wrote it (elaboration sets it; no part of identity)
    span: object = field(default=None, compare=False, repr=False)


@node
class Call(Applied):
    """A builtin call; ``fn`` is a key of :data:`clbl.builtins.BUILTINS`."""

    fn: str
    args: tuple[Expr, ...]
    ty: str
    site: int | None = None
    span: object = field(default=None, compare=False, repr=False)


@node
class Select(Expr):
    """``cond ? then : otherwise`` with a scalar bool condition."""

    cond: Expr
    then: Expr
    otherwise: Expr
    ty: str

    def children(self):
        return (self.cond, self.then, self.otherwise)


@node
class Swizzle(Expr):
    base: Expr
    indices: tuple[int, ...]
    ty: str

    def children(self):
        return (self.base,)


@node
class Construct(Applied):
    """A vector from parts, or a scalar conversion (one argument, scalar ``ty``)."""

    ty: str
    args: tuple[Expr, ...]


@node
class BLCall(Applied):
    """A band-limited primitive (key of clbl.bandlimit.primitives.PRIMITIVES),
    componentwise over its arguments ``(x, w[, n])``."""

    prim: str
    args: tuple[Expr, ...]
    ty: str


@node
class LibCall(Applied):
    """A call of a device-library function (a key of clbl.library.FUNCTIONS), or of an
    intrinsic each target spells its own way; only library bodies contain these."""

    fn: str
    args: tuple[Expr, ...]
    ty: str


@node
class Table(Expr):
    """``name[index]``: an element of a constant table of the device library
    (clbl.library.registry.TABLES); only library bodies contain these."""

    name: str
    index: Expr
    ty: str

    def children(self):
        return (self.index,)


@node
class Sum(Expr):
    """Σ body for the int ``var`` = lo..hi (inclusive), ``body`` reading ``Input(var, "int")``:
    a loop in the printed code, whose bounds may differ per pixel.  Only library bodies contain
    these; the lowering keeps the parts of ``body`` that do not read ``var`` outside the loop."""

    var: str
    lo: Expr
    hi: Expr
    body: Expr
    ty: str

    def children(self):
        return (self.lo, self.hi, self.body)


@node
class Piecewise(Expr):
    """A recognized piecewise-polynomial subprogram (clbl.bandlimit.forms): it computes
    ``body``; band-limiting replaces it as one unit by the exact blur of ``form``, a sum of
    products of univariate piecewise polynomials of the ``atoms`` (scalar subexpressions of
    ``body``).  ``form`` is opaque to the IR (hashable, owned by the band-limiting layer)."""

    body: Expr
    atoms: tuple[Expr, ...]
    form: object
    ty: str
    site: int

    def children(self):
        return self.atoms + (self.body,)


@node
class ScreenDerivative(Expr):
    """GLSL's ``dFdx(arg)`` (``axis`` "x") or ``dFdy(arg)`` ("y"): elaboration makes it, and
    clbl.shader resolves it, before any other pass, into the derivative of ``arg`` through the
    program times the pixel's step in the texture coordinate (clbl.bandlimit.screen)."""

    arg: Expr
    axis: str
    ty: str

    def children(self):
        return (self.arg,)


@node
class LoopVar(Expr):
    """Inside the body of the :class:`Loop` numbered ``owner``: its value ``index`` (a state
    variable's value at the start of the iteration, or one of the loop-invariant values)."""

    owner: object  # an int from elaboration; a derived loop's: a tuple (clbl.bandlimit.derivatives)
    index: int
    ty: str


@node
class Loop(Expr):
    """A loop that stays a loop (clbl.ir.loops): ``count`` iterations over the state
    ``args[:states]`` (initial values), each computing ``next`` (the new state) and ``stop``
    (bool: the pixel leaves the loop after this iteration) from the :class:`LoopVar` leaves of
    this ``owner``: index i < states is the state, the rest ``args[states:]``, values the loop
    reads but never changes.  The body is closed (it reads only its LoopVars and constants) and
    is no child: passes over the DAG see the loop as one opaque node of its ``args``, and only
    :class:`LoopOut` reads it.  A pixel that stopped keeps its state."""

    owner: object
    args: tuple[Expr, ...]
    states: int
    next: tuple[Expr, ...]
    stop: Expr
    count: int
    ty: str = "loop"
    span: Span | None = field(default=None, compare=False, repr=False)  # the source's for loop

    def children(self):
        return self.args


@node
class LoopOut(Expr):
    """The final value of state variable ``index`` of ``loop``."""

    loop: Loop
    index: int
    ty: str

    def children(self):
        return (self.loop,)


@node
class Guard(Expr):
    """``value``, but ``fallback`` wherever a component of ``value`` is not finite: a
    band-limited shader falls back to the shader itself there (clbl.bandlimit.transform), so no
    rule makes a NaN or an infinity the original does not.  With ``cond`` (a bool), the
    fallback where ``cond`` holds instead: a lazy select (clbl.ir.build.lazy, in shaders and
    in the device library), whose two sides are each computed only where a pixel takes it.
    ``fallback`` is no child: the printed code computes it only where it is needed (a branch;
    on OpenCL, where a lane needs it), and passes over the DAG see the value (and the
    condition) alone."""

    value: Expr
    fallback: Expr
    ty: str
    cond: Expr | None = None

    def children(self):
        return (self.value,) if self.cond is None else (self.value, self.cond)


@node
class Param(Expr):
    """A float kernel argument (``params[index]``): fitted coefficients change
    without recompiling the kernel."""

    index: int
    ty: str = "float"


TRUE = Const(True, "bool")
FALSE = Const(False, "bool")
