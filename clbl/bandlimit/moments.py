"""The ``moments`` width model: a mean and a variance carried through every node.

After Yang & Barnes (EG 2018, *Approximate Program Smoothing Using Mean-Variance Statistics*),
each node e of the original shader gets (μ_e, v_e), IR expressions of its value's mean and
variance over the pixel filter, from its children's: the inputs start at uv ~ (uv, σ²) with σ
the footprint, every other input and constant at (value, 0).  A replaced node's width is then
√v of its argument, the spread of the value the primitive actually sees, where the dataflow
model passes on a width only: after ``fract`` blurs towards ½, dataflow still reports the
input's width scaled by the frequency, while the variance of ``fract(X)`` saturates at 1/12,
which is what the next node (``r² = ss² + tt²``, then ``step(r², c)``) needs (docs/moments.md).

The rules (the children taken independent, so every covariance is dropped):

* sums add variances; a product μ_aμ_b, μ_a²v_b + μ_b²v_a + v_av_b (exact for independent
  factors); a square of one node μ² + v and 4μ²v + 2v² (X Gaussian); a quotient by a value of
  zero variance scales, otherwise first order;
* a builtin f with a band-limiting rule: E[f(X)] is the rule's band-limited f at the means of
  its arguments and the width √v_g of its argument g (the same rule table the transform uses),
  and Var f(X) = E[f(X)²] − E[f(X)]² with the second moment from :data:`SECOND`: exact blurs of
  the squared piecewise polynomial for fract, saturate, clamp, smoothstep (clbl.bandlimit.pwblur,
  every kernel), from the mean for step and sign, μ² + v for abs, the kernel's primitive at a
  doubled argument for sin, cos, exp and the square (E[cos 2X] = cos_K(2μ, 2w)), Clark's
  formulas for min and max of two normal values, and a stationary approximation for the
  noises;
* a select on a comparison g ≥ 0 blends by s = step_K(μ_g, √v_g): mean sμ_a + (1 − s)μ_b,
  variance sv_a + (1 − s)v_b + s(1 − s)(μ_a − μ_b)² (the between-branch term);
* builtins without a rule: the delta method where the derivative is simple (sqrt,
  inversesqrt, log, length), else the mean of the arguments' variances (the dataflow model's
  averaging, in variances).

Everything is IR built from existing builtins and primitives, so every target prints it.
"""

from __future__ import annotations

import functools
import math
from typing import Callable, cast

from clbl.bandlimit import forms as F
from clbl.bandlimit import piecewise as pw
from clbl.bandlimit import pwblur
from clbl.bandlimit.recognize import emit
from clbl.bandlimit.primitives import TINY_W
from clbl.bandlimit.rules import RULES, Options, prim
from clbl.bandlimit.widths import loop_spread, vanishing
from clbl.builtins import BUILTINS
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.make import make_convert, make_swizzle
from clbl.ir.mapper import Mapper
from clbl.lang import types as T

COMPARISONS = ("lt", "le", "gt", "ge")
TINY = 1e-12
#: the noises' variance far from band-limiting (the plain noise's) and the feature scale ℓ at
#: which half of it is within a footprint: Var ≈ V0·σ²/(σ² + ℓ²) (docs/moments.md)
NOISE_VARIANCE = {"pnoise": 0.0625, "gabor": 0.25}
NOISE_SCALE = {"pnoise": 0.35, "gabor": 0.2}


# ---- the squared piecewise polynomials, as univariate forms (compile time, float64) ----------

def _uni(phi: pw.Outer) -> pw.Uni:
    return pw.compose(phi, pw.VARIABLE)


@functools.cache
def _squares() -> dict[str, pw.Uni]:
    fract = _uni(F.FRACT)
    sat = _uni(F.clamp_outer(0.0, 1.0))
    smooth = pw.mul(pw.mul(sat, sat), pw.add(pw.constant(3.0), pw.scale(sat, -2.0)))
    return {"fract": pw.mul(fract, fract), "sat": pw.mul(sat, sat),
            "smooth": pw.mul(smooth, smooth)}


def _blurred_square(name: str, m: N.Expr, w: N.Expr, kernel: str) -> N.Expr:
    """E[f(X)²] for X ~ (m, w²) under ``kernel``: the exact blur of f², componentwise."""
    uni, ops = _squares()[name], pwblur.IROps()
    parts = [pwblur.blur(uni, B.component(m, i), B.component(w, i) if T.size(w.ty) > 1 else w,
                         kernel, ops) for i in range(T.size(m.ty))]
    return parts[0] if len(parts) == 1 else N.Construct(m.ty, tuple(parts))


# ---- second moments E[f(X)²] of the builtins with a rule ------------------------------------
# each: (argument means, argument variances, band-limited mean of f, width of g, options)

def _sq(x):
    return B.mul(x, x)


def _phi_gauss(z):
    """(Φ(z), φ(z)) of the standard normal, as IR."""
    cdf = prim("step0", z, B.ONE, Options("gauss"))
    pdf = B.mul(B.f(1.0 / math.sqrt(2.0 * math.pi)), B.call("exp", B.mul(B.f(-0.5), _sq(z))))
    return cdf, pdf


def _clark_max2(m, v):
    """E[max(a, b)²] for independent normal a, b (Clark 1961)."""
    (ma, mb), (va, vb) = m[:2], v[:2]
    theta = B.call("sqrt", B.call("max", B.add(va, vb), B.f(TINY)))
    alpha = B.div(B.sub(ma, mb), theta)
    cdf, pdf = _phi_gauss(alpha)
    return B.add(B.add(B.mul(B.add(_sq(ma), va), cdf),
                       B.mul(B.add(_sq(mb), vb), B.sub(B.ONE, cdf))),
                 B.mul(B.mul(B.add(ma, mb), theta), pdf))


def _min2(m, v, mean, w, o):  # min(a, b) = −max(−a, −b), so the same second moment
    return _clark_max2([B.neg(m[0]), B.neg(m[1])], v)


def _clamp2(m, v, mean, w, o):
    x, lo, hi = m
    if isinstance(lo, N.Const) and isinstance(hi, N.Const) and hi.value > lo.value:
        span = B.sub(hi, lo)
        t = B.div(B.sub(x, lo), span)
        sat = prim("sat", t, B.div(w, span), o)
        sat2 = _blurred_square("sat", t, B.div(w, span), o.kernel)
        return B.add(B.add(_sq(lo), B.mul(B.mul(B.f(2.0), B.mul(lo, span)), sat)),
                     B.mul(_sq(span), sat2))
    return None  # non-constant bounds: the fallback


def _mod2(m, v, mean, w, o):
    x, c = m
    return B.mul(_sq(c), _blurred_square("fract", B.div(x, c), w, o.kernel))


def _smooth2(m, v, mean, w, o):
    e0, e1, x = m
    return _blurred_square("smooth", B.div(B.sub(x, e0), B.sub(e1, e0)), w, o.kernel)


SECOND = {
    "abs": lambda m, v, mean, w, o: B.add(_sq(m[0]), v[0]),
    "sign": lambda m, v, mean, w, o: B.ONE,
    "step": lambda m, v, mean, w, o: mean,  # a 0/1 value is its own square
    "fract": lambda m, v, mean, w, o: _blurred_square("fract", m[0], w, o.kernel),
    "mod": _mod2,
    "saturate": lambda m, v, mean, w, o: _blurred_square("sat", m[0], w, o.kernel),
    "clamp": _clamp2,
    "smoothstep": _smooth2,
    "min": _min2,
    "max": lambda m, v, mean, w, o: _clark_max2(m, v),
    "sin": lambda m, v, mean, w, o: B.mul(B.f(0.5), B.sub(
        B.ONE, prim("cos", B.mul(B.f(2.0), m[0]), B.mul(B.f(2.0), w), o))),
    "cos": lambda m, v, mean, w, o: B.mul(B.f(0.5), B.add(
        B.ONE, prim("cos", B.mul(B.f(2.0), m[0]), B.mul(B.f(2.0), w), o))),
    "exp": lambda m, v, mean, w, o: prim("exp", B.mul(B.f(2.0), m[0]), B.mul(B.f(2.0), w), o),
}
#: smooth functions given a clamped-domain rule (Moments._clamped), with their value at a point
POINT_VALUES: dict[str, Callable[..., float]] = {
    "sin": math.sin, "cos": math.cos, "exp": math.exp, "sqrt": math.sqrt, "log": math.log,
    "inversesqrt": lambda x: 1.0 / math.sqrt(x), "pow": lambda x, c: math.pow(x, c)}


def _clamp_bounds(arg: N.Expr):
    """(X, (a, b)) where ``arg`` is clamp(X, a, b) with constants a < b (saturate is [0, 1]),
    or an affine function of one, c·clamp(X, a, b) + d = clamp(c·X + d, ...) (seen through
    recognized piecewise nodes); else None.  Scalars only."""
    if isinstance(arg, N.Piecewise):
        arg = arg.body
    if T.size(arg.ty) != 1:
        return None
    if isinstance(arg, N.Call):
        if arg.fn == "saturate":
            return arg.args[0], (0.0, 1.0)
        if arg.fn == "clamp":
            ends = [a.value for a in arg.args[1:] if isinstance(a, N.Const)]
            if len(ends) == len(arg.args) - 1:  # constant bounds
                lo, hi = (float(v) for v in ends)
                return (arg.args[0], (lo, hi)) if hi > lo else None
        return None
    if not isinstance(arg, N.Op):
        return None
    if arg.op == "neg":
        inner = _clamp_bounds(arg.args[0])
        return None if inner is None else (B.neg(inner[0]), (-inner[1][1], -inner[1][0]))
    if arg.op not in ("add", "sub", "mul", "div"):
        return None
    a, b = arg.args
    if isinstance(a, N.Const) and arg.op in ("add", "mul"):
        k, known = 1, a
    elif isinstance(b, N.Const):
        k, known = 0, b
    else:
        return None
    c, inner = float(known.value), _clamp_bounds(arg.args[k])
    if inner is None or (arg.op in ("mul", "div") and c == 0):
        return None
    x, (lo, hi) = inner
    if arg.op in ("add", "sub"):
        d = c if arg.op == "add" else -c
        return B.add(x, B.f(d)), (lo + d, hi + d)
    scale = c if arg.op == "mul" else 1.0 / c
    ends = sorted((lo * scale, hi * scale))
    return B.mul(x, B.f(scale)), (ends[0], ends[1])


#: the staircases: floor x = x − fract x, whose variance is taken as the input's (first order:
#: exact in the limit of wide footprints up to the 1/12 of fract, an overestimate where the
#: footprint sees no step)
STAIRCASES = ("floor", "ceil", "trunc", "round")


class Moments(Mapper):
    """(mean, variance) of every node of the original shader, as IR; ``B.ZERO`` variance
    where a value is exact.  ``width(site, g)`` = √Var g, the width model's interface."""

    needs_kernel = True

    def __init__(self, kernel: str):
        super().__init__()
        self.options = Options(kernel)

    def width(self, site: int, arg: N.Expr) -> N.Expr:
        """The standard deviation of ``arg``, 0 where the footprint is: second moments less
        squared means cancel to a rounding error, not to 0, and a width that does not vanish
        with the footprint would keep the band-limited shader from being the shader itself
        there (docs/method.md §4)."""
        return vanishing(self.sd(self(arg)[1]))

    @staticmethod
    def sd(v: N.Expr) -> N.Expr:
        return B.ZERO if B.is_zero(v) else B.call("sqrt", v)

    # ---- leaves

    def map_Const(self, e):
        return e, B.ZERO

    map_Param = map_Uniform = map_Const

    def map_Input(self, e):
        if e.name == "uv":
            sigma = N.Input("sigma", "vec2")
            return e, B.mul(sigma, sigma)
        return e, B.ZERO

    # ---- structure

    def map_Swizzle(self, e):
        m, v = self(e.base)
        swz = lambda x: make_swizzle(x, e.indices)  # noqa: E731
        if B.is_zero(v):
            return swz(m), B.ZERO
        return swz(m), (v if T.size(v.ty) == 1 else swz(v))

    def map_Construct(self, e):
        pairs = [self(a) for a in e.args]
        # (a scalar Construct is a conversion, float(i) of an int: its mean is converted too)
        mean = N.Construct(e.ty, tuple(m for m, _ in pairs)) if T.is_vector(e.ty) else (
            make_convert(pairs[0][0], e.ty))
        if all(B.is_zero(v) for _, v in pairs):
            return mean, B.ZERO
        if not T.is_vector(e.ty):
            return mean, pairs[0][1]
        parts = tuple(B.broadcast(v, a.ty) if not B.is_zero(v) or T.size(a.ty) == 1 else
                      B.broadcast(B.ZERO, a.ty) for (_, v), a in zip(pairs, e.args))
        return mean, N.Construct(e.ty, parts)

    def map_Piecewise(self, e):
        """A recognized piecewise subprogram of independent atoms: its mean is the exact blur
        of its form and its second moment the exact blur of the form squared (a product of
        forms stays a sum of products of univariate pieces), so r² = ss² + tt² of circles
        gets the true spread, bounded where fract has blurred to uniform."""
        pairs = [self(a) for a in e.atoms]
        if all(B.is_zero(v) for _, v in pairs):
            return e, B.ZERO
        if not isinstance(e.form, F.Form):  # a cell function (clbl.bandlimit.cells)
            return self(e.body)
        try:
            square = F.mul(e.form, e.form)
        except pw.Unsupported:
            return self(e.body)
        means = [m for m, _ in pairs]
        sds = [self.sd(v) for _, v in pairs]
        mean = emit(e.form, means, sds, self.options.kernel)
        e2 = emit(square, means, sds, self.options.kernel)
        return mean, B.call("max", B.sub(e2, _sq(mean)), B.ZERO)

    def map_BLCall(self, e):
        raise TypeError("moments are taken of the original shader, not a band-limited one")

    def map_Loop(self, e):
        return [self(a)[1] for a in e.args]

    def map_LoopOut(self, e):
        """A loop that stays a loop: its value, with the mean variance of what it reads."""
        return e, loop_spread(self(e.loop), e.ty)

    # ---- operators

    def map_Op(self, e):
        if not T.is_float(e.ty) or e.op == "bits":
            return e, B.ZERO  # ints and bools (and floats of their bits) pass through exactly
        pairs = [self(a) for a in e.args]
        (ma, va) = pairs[0]
        if e.op == "neg":
            return B.neg(ma), va
        (mb, vb) = pairs[1]
        if e.op in ("add", "sub"):
            return (B.add(ma, mb) if e.op == "add" else B.sub(ma, mb)), B.add(va, vb)
        if e.op == "mul":
            if e.args[0] is e.args[1] or e.args[0] == e.args[1]:  # a square of one value
                mean = B.add(_sq(ma), va)
                return mean, B.add(B.mul(B.f(4.0), B.mul(_sq(ma), va)),
                                   B.mul(B.f(2.0), _sq(va)))
            var = B.add(B.add(B.mul(_sq(ma), vb), B.mul(_sq(mb), va)), B.mul(va, vb))
            return B.mul(ma, mb), var
        if e.op == "div":
            mean = B.div(ma, mb)
            var = B.div(va, _sq(mb))
            if not B.is_zero(vb):  # first order in the divisor
                var = B.add(var, B.div(B.mul(_sq(ma), vb), _sq(_sq(mb))))
            return mean, var
        if e.op == "mod":  # x mod c = c·fract(x / c)
            return self(B.mul(e.args[1], B.call("fract", B.div(e.args[0], e.args[1]))))
        raise TypeError(f"no moment rule for the float operator {e.op!r}")

    def map_Select(self, e):
        (mt, vt), (me, ve) = self(e.then), self(e.otherwise)
        c = e.cond
        if isinstance(c, N.Op) and c.op in COMPARISONS and T.is_float(c.args[0].ty):
            a, b = c.args
            g = B.sub(a, b) if c.op in ("gt", "ge") else B.sub(b, a)  # true where g >= 0
            mg, vg = self(g)
            if not B.is_zero(vg):
                s = prim("step0", mg, self.sd(vg), self.options)
                mean = B.add(B.mul(mt, s), B.mul(me, B.sub(B.ONE, s)))
                between = B.mul(B.mul(s, B.sub(B.ONE, s)), _sq(B.sub(mt, me)))
                var = B.add(B.add(B.mul(vt, s), B.mul(ve, B.sub(B.ONE, s))), between)
                return mean, var
        mean = B.select(c, mt, me)
        if B.is_zero(vt) and B.is_zero(ve):
            return mean, B.ZERO
        return mean, B.select(c, vt if not B.is_zero(vt) else B.broadcast(B.ZERO, ve.ty),
                              ve if not B.is_zero(ve) else B.broadcast(B.ZERO, vt.ty))

    # ---- builtins

    def map_Call(self, e):
        pairs = [self(a) for a in e.args]
        means = tuple(m for m, _ in pairs)
        variances = [v for _, v in pairs]
        if not T.is_float(e.ty):
            return e, B.ZERO
        if all(B.is_zero(v) for v in variances):
            return e, B.ZERO  # exact inputs: the node is exact too
        if e.fn in POINT_VALUES:
            clamped = self._clamped(e, means)
            if clamped is not None:
                return clamped
        if e.fn in RULES:
            rule = RULES[e.fn]
            mg, vg = self(rule.argument(e.args))
            w = self.sd(vg)
            mean = rule.apply(means, w, self.options)
            if BUILTINS[e.fn].vector_args:  # the noises
                return mean, self._noise_variance(e.fn, vg, means)
            if e.fn in STAIRCASES:
                return mean, vg
            second = SECOND.get(e.fn)
            e2 = second(means, variances, mean, w, self.options) if second else None
            if e2 is None:
                return mean, B.mean(variances)
            # E f² − (E f)² cancels to rounding where the inputs are exact: there it is 0, so
            # that the width of what depends on it vanishes with the footprint (method.md §4)
            exact = B.cmp("le", B.mean(variances), B.f(TINY_W * TINY_W))
            return mean, B.select(exact, B.ZERO, B.call("max", B.sub(e2, _sq(mean)), B.ZERO))
        return self._delta(e, means, variances)

    def _noise_variance(self, fn: str, v: N.Expr, means) -> N.Expr:
        """Stationary noise: of its variance V0, the part inside a footprint of variance σ²
        (per axis, averaged) is about V0·σ²/(σ² + ℓ²), ℓ its feature scale (for gabor, ℓ over
        the frequency argument)."""
        s2 = B.mean([B.component(v, 0), B.component(v, 1)]) if T.size(v.ty) > 1 else v
        scale = NOISE_SCALE[fn]
        l2 = B.f(scale * scale) if fn != "gabor" else B.div(B.f(scale * scale), _sq(means[1]))
        return B.mul(B.f(NOISE_VARIANCE[fn]), B.div(s2, B.add(s2, l2)))

    # ---- a smooth function of a clamped value (Li et al.'s clamped domain, docs/moments.md)

    def _clamped(self, e: N.Call, means):
        """f(clamp(X, a, b)) for X ~ N(μ, σ²) and constants a < b: the clamped value is a point
        mass at a (probability Φ(α)), one at b (1 − Φ(β)) and X truncated to [a, b] between,
        so E f = Φ(α)f(a) + (1 − Φ(β))f(b) + Z·E f(T) and likewise E f², with T's mean and
        variance the truncated normal's and E f(T), E f(T)² from f's own rule at them.  None
        where the argument is no such clamp or f is not finite at a bound."""
        bounds = _clamp_bounds(e.args[0])
        if bounds is None or (e.fn == "pow" and not isinstance(e.args[1], N.Const)):
            return None
        x, (lo, hi) = bounds
        extra = [float(cast(N.Const, a).value) for a in e.args[1:]]  # pow's: checked above
        try:
            f_lo, f_hi = (POINT_VALUES[e.fn](c, *extra) for c in (lo, hi))
        except (ValueError, ZeroDivisionError, OverflowError):
            return None
        if not (math.isfinite(f_lo) and math.isfinite(f_hi)):
            return None
        mu, var = self(x)
        if B.is_zero(var) or T.size(mu.ty) != 1:
            return None
        sd = B.call("sqrt", B.call("max", var, B.f(TINY)))
        alpha, beta = (B.div(B.sub(B.f(c), mu), sd) for c in (lo, hi))
        (c_lo, d_lo), (c_hi, d_hi) = _phi_gauss(alpha), _phi_gauss(beta)
        p_lo, p_hi = c_lo, B.sub(B.ONE, c_hi)
        z = B.call("max", B.sub(c_hi, c_lo), B.f(1e-6))
        shift = B.div(B.sub(d_lo, d_hi), z)
        t_mean = B.call("clamp", B.add(mu, B.mul(sd, shift)), B.f(lo), B.f(hi))
        t_var = B.mul(var, B.sub(B.add(B.ONE, B.div(B.sub(B.mul(alpha, d_lo), B.mul(beta, d_hi)),
                                                    z)), _sq(shift)))
        t_var = B.call("clamp", t_var, B.ZERO, B.f((hi - lo) ** 2 / 4.0))
        inner = self._smooth(e, (t_mean, *e.args[1:]), t_var)
        if inner is None:
            return None
        m_t, e2_t = inner
        mid = B.sub(B.sub(B.ONE, p_lo), p_hi)
        mean = B.add(B.add(B.mul(p_lo, B.f(f_lo)), B.mul(p_hi, B.f(f_hi))), B.mul(mid, m_t))
        e2 = B.add(B.add(B.mul(p_lo, B.f(f_lo * f_lo)), B.mul(p_hi, B.f(f_hi * f_hi))),
                   B.mul(mid, e2_t))
        return mean, B.call("max", B.sub(e2, _sq(mean)), B.ZERO)

    def _smooth(self, e: N.Call, means, v: N.Expr):
        """(E f(Y), E f(Y)²) of a smooth f for Y of mean ``means[0]`` and variance ``v``:
        the band-limited f and its second moment where f has a rule, else first order."""
        if e.fn in RULES and e.fn in SECOND:
            w = self.sd(v)
            mean = RULES[e.fn].apply(means, w, self.options)
            return mean, SECOND[e.fn](means, [v], mean, w, self.options)
        call = N.Call(e.fn, tuple(means), e.ty)
        mean, var = self._delta(call, means, [v])
        return mean, B.add(_sq(mean), var)

    def _delta(self, e: N.Call, means, variances):
        mean = B.call(e.fn, *means, ty=e.ty)
        x, v = means[0], variances[0]
        if e.fn == "pow" and isinstance(means[1], N.Const):  # d/dx x^c = c·x^(c−1)
            c = float(means[1].value)
            slope = B.mul(B.f(c), B.call("pow", B.call("max", x, B.f(TINY)), B.f(c - 1.0)))
            return mean, B.mul(_sq(slope), v)
        if e.fn == "sqrt":
            return mean, B.div(v, B.mul(B.f(4.0), B.call("max", x, B.f(TINY))))
        if e.fn == "inversesqrt":  # d/dx x^(-1/2) = -x^(-3/2) / 2
            x = B.call("max", x, B.f(TINY))
            return mean, B.div(v, B.mul(B.f(4.0), B.mul(_sq(x), x)))
        if e.fn == "log":
            return mean, B.div(v, B.call("max", _sq(x), B.f(TINY)))
        if e.fn == "length" and T.size(x.ty) > 1 and not B.is_zero(v):
            norm2 = B.call("max", B.call("dot", x, x), B.f(TINY))
            return mean, B.div(B.call("dot", B.mul(x, x), B.broadcast(v, x.ty)), norm2)
        live = [vv for vv, a in zip(variances, e.args) if T.is_float(a.ty)]
        var = B.mean(live)
        if T.size(var.ty) > T.size(e.ty):  # a reduction: the mean of the components
            var = B.mean([B.component(var, i) for i in range(T.size(var.ty))])
        return mean, var

