"""GLSL's screen-space derivatives, as clbl computes the footprint.

``dFdx(e)`` is the change of ``e`` from a pixel to the next along the screen's x: the
derivative of ``e`` through the program with respect to the texture coordinate
(:class:`clbl.bandlimit.derivatives.Derivative`, forward mode on the IR) times the pixel's
step in it.  The footprint input ``sigma`` = (σ_s, σ_t) is the pixel filter's deviation in
texture units, σ_px = 0.5 pixel times |∇s| (docs/method.md), so a pixel's step along s is
σ_s / σ_px.  dFdx takes the step along s and dFdy along t: exact on a canvas facing the
camera (every 2-D convention: Shadertoy's fragCoord, gl_FragCoord, UV), where s grows with x
and t with y; on a surface seen at an angle it is the axis-aligned part of the Jacobian (the
full footprint covariance is to come), and fwidth = |dFdx| + |dFdy| is within √2 of GL's.
Under the paper's ``--footprint l1`` (σ = |∂s/∂x| + |∂s/∂y|) the step is σ itself, so the
derivatives read twice GL's there.  GL's own dFdx is a difference across a 2×2 quad; this is
the derivative at the pixel's centre, which the quad difference approximates.
"""

from __future__ import annotations

from clbl.bandlimit.derivatives import Derivative
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.mapper import IdentityMapper, walk

#: the pixel filter's deviation in pixels the footprint input is computed with (Settings)
SIGMA_PX = 0.5


#: the pixel step of a 4×4 supersampling grid, in pixels: the derivatives GL computes at each
#: sample of 16× supersampling
SUPERSAMPLED_STEP = 0.25


class _Resolve(IdentityMapper):
    def __init__(self, scale: float = 1.0):
        super().__init__()
        self.derivative = Derivative()
        self.scale = scale

    def map_ScreenDerivative(self, e):
        arg = self(e.arg)  # an inner dFdx is resolved first
        d = self.derivative(arg)[0 if e.axis == "x" else 1]
        if B.is_zero(d):
            return B.broadcast(B.ZERO, e.ty)
        step = B.mul(B.component(N.Input("sigma", "vec2"), 0 if e.axis == "x" else 1),
                     B.f(self.scale / SIGMA_PX))
        return B.mul(d, step)


def has_screen_derivatives(root: N.Expr) -> bool:
    return any(isinstance(e, N.ScreenDerivative) for e in walk(root))


def resolve_screen_derivatives(root: N.Expr, scale: float = 1.0) -> N.Expr:
    """``root`` with every dFdx and dFdy node computed (the same object if it has none), over
    ``scale`` pixels: 1 as GL draws the shader, SUPERSAMPLED_STEP as each sample of 16×
    supersampling draws it (an fwidth-sized smoothstep a quarter as wide, a line one pixel
    wide a quarter pixel wide: 0 would take the line away)."""
    if not has_screen_derivatives(root):
        return root
    return _Resolve(scale)(root)
