"""Pulse trains of a frame value (docs/piecewise.md): a comparison of fract(g) with a duty d
that is the same at every pixel but known only when the shader runs (a uniform, a threshold
that moves with time).  The piecewise algebra takes constant thresholds; this one has its own
exact rule (clbl.bandlimit.transform), and the recognizer (clbl.bandlimit.recognize) leaves it
to that rule rather than take fract(g) − d in as one smooth atom, which it is not."""

from __future__ import annotations

from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.mapper import input_names
from clbl.lang import types as T
from clbl.scene.inputs import PER_PIXEL


def _frame_value(e: N.Expr) -> bool:
    """A value of the frame alone (uniforms, time) that no constant folding fixed: the same at
    every pixel, its value known only when the shader runs."""
    return not isinstance(e, N.Const) and T.is_float(e.ty) and not input_names(e) & PER_PIXEL


def pulse(c: N.Op) -> tuple[N.Expr, N.Expr, bool] | None:
    """(g, d, above) where the comparison ``c`` is a pulse train of a frame value: true where
    fract(g) ≥ d (``above``) or where d ≥ fract(g), d a value of the frame (a uniform duty, a
    threshold that moves with time).  The piecewise algebra takes constant thresholds; this
    one is exact by the identity [fract(g) ≥ d] = 1 − d − fract(g − d) + fract(g) for d in
    [0, 1] (d clamped: outside, the comparison is constant), a sum of sawtooth blurs."""
    a, b = c.args
    x, y = (a, b) if c.op in ("gt", "ge") else (b, a)  # true where x − y ≥ 0
    if B.is_zero(y) and isinstance(x, N.Op) and x.op == "sub":
        x, y = x.args
    for f, d, above in ((x, y, True), (y, x, False)):
        if (isinstance(f, N.Call) and f.fn == "fract" and f.ty == "float"
                and _frame_value(d) and not _frame_value(f.args[0])):
            return f.args[0], d, above
    return None
