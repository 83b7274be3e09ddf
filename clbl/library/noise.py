"""Improved Perlin noise, Gabor noise and their band-limited forms, written once for the shading
languages (GLSL, HLSL, WGSL) in the library notation.

clbl/noise.py and clbl/bandlimit/noise.py are the float32 / float64 references and document the
math.  OpenCL keeps its hand-written lane versions (kernels/noise.cl, kernels/bl_pnoise.cl): the
permutation-table gathers there run lane by lane into private arrays, and Gabor's cell loop runs to
the largest reach over the lanes with the other lanes masked, which the scalar description here
(one pixel, a loop to its own reach) does not express; bench/noise.py measures those.
"""

from __future__ import annotations

import math

from clbl import noise as Z
from clbl.library.common import INV_SQRT_2PI, SQRT1_2
from clbl.library.dsl import (call, ceil, clamp, cos, exp, floor, fmax, fmin, lift, loop_sum,
                              ne, sel, sin, sqrt, table, to_float, to_int, to_uint)
from clbl.library.registry import function, intrinsic, table as register_table
from clbl.library.spec import (GABOR_VAR_CAP, KERNELS, PNOISE_CAP, PNOISE_KAPPA,
                               PNOISE_MOMENTS, PNOISE_SPLIT, SQRT3, SQRT6, TINY_W, Filter)

# The permutation, four entries to a word: 64 uint32 instead of 512 ints.  A private array
# indexed at run time is what WGSL and HLSL offer, and Mesa's Vulkan driver compiles one of 512
# elements in 11 s, of 64 in under one (bench/export.py); GPUs do not mind either way.
register_table("clbl_perm_bytes", "uint",
               [sum(Z.PERM[4 * i + k] << (8 * k) for k in range(4)) for i in range(64)])
LATTICE_LIMIT = 1073741824.0  # float → int for lattice indices stays in int's range


def _perm(i):
    """PERM[i & 255] (the references' doubled table indexed by i <= 511)."""
    j = to_uint(i & 255)
    word = table("clbl_perm_bytes", to_int(j >> 2), "uint")
    return to_int((word >> ((j & 3) * 8)) & 255)


def _lattice(f):
    return to_int(clamp(f, -LATTICE_LIMIT, LATTICE_LIMIT))


def _fade(t):
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


def _lerp(a, b, t):
    return a + t * (b - a)


def _gradient(h):
    """(gx, gy) of hash h & 7: Z.GRAD_X = (1,-1,1,-1,1,-1,0,0), Z.GRAD_Y = (1,1,-1,-1,0,0,1,-1)."""
    g = h & 7
    odd = to_float(1 - 2 * (g & 1))
    gx = sel(g < 6, odd, 0.0)
    gy = sel(g < 4, to_float(1 - (g & 2)), sel(g < 6, 0.0, odd))
    return gx, gy


def _grad(h, dx, dy):
    gx, gy = _gradient(h)
    return gx * dx + gy * dy


@function("clbl_pnoise", "x", "y")
def _pnoise(x, y):
    """Improved Perlin noise (2002) at (x, y), about [-1, 1]."""
    fx0, fy0 = floor(x), floor(y)
    dx, dy = x - fx0, y - fy0
    ix, iy = _lattice(fx0) & 255, _lattice(fy0) & 255
    a, b = _perm(ix) + iy, _perm(ix + 1) + iy
    u, v = _fade(dx), _fade(dy)
    n00 = _grad(_perm(a), dx, dy)
    n10 = _grad(_perm(b), dx - 1.0, dy)
    n01 = _grad(_perm(a + 1), dx, dy - 1.0)
    n11 = _grad(_perm(b + 1), dx - 1.0, dy - 1.0)
    return _lerp(_lerp(n00, n10, u), _lerp(n01, n11, u), v)


# ---- Gabor -------------------------------------------------------------------------------
TWO_PI = float(Z.f32(2.0 * math.pi))
A2 = Z.BANDWIDTH ** 2
PI_A2 = float(Z.f32(math.pi * A2))
S0_SQ = 1.0 / (2.0 * math.pi * A2)


# exp of a non-positive argument and cos of |a| < 6434: OpenCL's inline lane forms
# (kernels/lanemath.cl; the library calls were 80% of Gabor's time on PoCL), the builtins elsewhere
intrinsic("exp_neg", 1, opencl="clbl_exp_neg", glsl="exp", hlsl="exp", wgsl="exp")
intrinsic("cos_lanes", 1, opencl="clbl_cos_lanes", glsl="cos", hlsl="cos", wgsl="cos")


def _cell_hash(ci, cj):
    h = (to_uint(ci) * 73856093) ^ (to_uint(cj) * 19349663)
    h = h ^ (h >> 16)
    h = h * 0x7FEB352D
    h = h ^ (h >> 15)
    h = h * 0x846CA68B
    return h ^ (h >> 16)


def _lcg(s):
    return s * 1664525 + 1013904223


def _unit(s):
    return to_float(s >> 8) * 5.9604644775390625e-08


def _gabor_norm(f):
    e = exp(-TWO_PI * f * f / A2)
    return 1.0 / sqrt(float(Z.IMPULSES) * (1.0 + e) / (4.0 * A2))


def _gabor_sum(x, y, ks, kt, es, et, rs, rt):
    """Σ over the cells within (rs, rt) of their impulses' env(dx, dy) cos(ks dx + kt dy),
    env = exp(-(es dx² + et dy²)): a loop over the cells, the impulses unrolled."""
    cx, cy = floor(x), floor(y)
    fx, fy = x - cx, y - cy
    ix, iy = _lattice(cx), _lattice(cy)

    def cell(di, dj):
        s = _cell_hash(ix + di, iy + dj)
        acc = None
        for _ in range(Z.IMPULSES):
            s = _lcg(s)
            ux = _unit(s)
            s = _lcg(s)
            uy = _unit(s)
            s = _lcg(s)
            wt = sel(ne(s >> 31, 0), 1.0, -1.0)
            dx, dy = fx - (to_float(di) + ux), fy - (to_float(dj) + uy)
            term = wt * call("exp_neg", -(es * (dx * dx) + et * (dy * dy))) * call(
                "cos_lanes", ks * dx + kt * dy)
            acc = term if acc is None else acc + term
        return acc

    return loop_sum("dj", -rt, rt, lambda dj: loop_sum("di", -rs, rs, lambda di: cell(di, dj)))


@function("clbl_gabor", "x", "y", "f", "om")
def _gabor(x, y, f, om):
    """Sparse-convolution Gabor noise of frequency f and orientation om, unit variance."""
    k = TWO_PI * f
    acc = _gabor_sum(x, y, k * cos(om), k * sin(om), PI_A2, PI_A2, lift(1, "int"), lift(1, "int"))
    return acc * _gabor_norm(f)


def _gabor_var(vs, vt, ks, kt):
    kps, kpt = ks * S0_SQ / vs, kt * S0_SQ / vt
    return sqrt(vs * vt) * (1.0 + exp(-(kps * kps * vs + kpt * kpt * vt)))


@function("clbl_bl_gabor", "x", "y", "ws", "wt", "f", "om")
def _bl_gabor(x, y, ws, wt, f, om):
    """Gabor noise under the Gaussian footprint (ws, wt): exact up to the envelope cap."""
    vs, vt = S0_SQ + ws * ws, S0_SQ + wt * wt
    k = TWO_PI * f
    ks, kt = k * cos(om), k * sin(om)
    amp = S0_SQ / sqrt(vs * vt) * exp(-0.5 * S0_SQ * (ks * ks * (ws * ws) / vs
                                                       + kt * kt * (wt * wt) / vt))
    cs, ct = fmin(vs, GABOR_VAR_CAP), fmin(vt, GABOR_VAR_CAP)
    scale = amp * sqrt(_gabor_var(vs, vt, ks, kt) / _gabor_var(cs, ct, ks, kt))
    rs, rt = to_int(ceil(4.0 * sqrt(cs))), to_int(ceil(4.0 * sqrt(ct)))
    acc = _gabor_sum(x, y, ks * S0_SQ / cs, kt * S0_SQ / ct, 0.5 / cs, 0.5 / ct, rs, rt)
    return acc * scale * _gabor_norm(f)


# ---- band-limited Perlin -----------------------------------------------------------------
# clbl/bandlimit/noise.py: pnoise as a sum over the 4x4 corners of separable terms
# g.x psi1 psi0 + g.y psi0 psi1, each psi blurred in closed form by the kernel's ramps R_3..R_6,
# with the ramps shared between the corners of an axis.

def _tail(a, s):
    """(Phi(-a/s), exp(-(a/s)^2 / 2))."""
    z = a / s
    e = exp(-0.5 * z * z)
    return 0.5 * call("clbl_erfc", z * SQRT1_2), e


def _ramps_gauss(u, s, big_p, e):
    """R_3..R_6 at u for N(0, s²), given P = Phi(u/s), E = exp(-(u/s)²/2)."""
    s2 = s * s
    r1 = u * big_p + s * (INV_SQRT_2PI * e)
    r2 = u * r1 + s2 * big_p
    r3 = u * r2 + 2.0 * s2 * r1
    r4 = u * r3 + 3.0 * s2 * r2
    r5 = u * r4 + 4.0 * s2 * r3
    r6 = u * r5 + 5.0 * s2 * r4
    return [r3, r4, r5, r6]


def _ramps(u, s, kernel):
    """R_3..R_6 at u for the box or tent kernel of width s: 0 left of the support, the local
    polynomial inside, the moments right of it."""
    c4, c6 = PNOISE_MOMENTS[kernel]
    s2 = s * s
    h = (SQRT3 if kernel == Filter.BOX else SQRT6) * s
    m2, m4, m6 = s2, c4 * (s2 * s2), c6 * (s2 * s2 * s2)
    u2 = u * u
    beyond = [u2 * u + 3.0 * u * m2, u2 * u2 + 6.0 * u2 * m2 + m4,
              u2 * u2 * u + 10.0 * u2 * u * m2 + 5.0 * u * m4,
              u2 * u2 * u2 + 15.0 * u2 * u2 * m2 + 15.0 * u2 * m4 + m6]
    d = u + h
    dn = d * d * d * d
    up = fmax(u, 0.0)
    un = up * up * up * up * up
    if kernel == Filter.TENT:
        dn = dn * d
    out = []
    for j in range(3, 7):
        if kernel == Filter.BOX:
            inside = dn / (float(2 * (j + 1)) * h)
        else:
            inside = (dn - 2.0 * un) / (float((j + 1) * (j + 2)) * (h * h))
        out.append(sel(u <= -h, 0.0, sel(u < h, inside, beyond[j - 3])))
        dn = dn * d
        un = un * up
    return out


def _unblurred(u, tiny, r):
    """Where w <= 1e-7: the ramps of no blur, u+^j."""
    up = fmax(u, 0.0)
    un = up * up * up
    out = []
    for j in range(4):
        out.append(sel(tiny, un, r[j]))
        un = un * up
    return out


def _inner(tau, own, other, mid, right, kernel, m2, m4, m6):
    u = -tau
    u2 = u * u
    near = u > PNOISE_SPLIT
    l0 = (1.0 + u2 * u * (10.0 + u * (15.0 + 6.0 * u)) + m2 * u * (30.0 + u * (90.0 + 60.0 * u))
          + m4 * (15.0 + 30.0 * u))
    l1 = (u + u2 * u2 * (10.0 + u * (15.0 + 6.0 * u)) + m2 * u2 * (60.0 + u * (150.0 + 90.0 * u))
          + m4 * (10.0 + u * (75.0 + 90.0 * u)) + 6.0 * m6)
    left0 = l0 + (10.0 * other[0] + 15.0 * other[1] + 6.0 * other[2])
    left1 = l1 - (10.0 * other[0] + 25.0 * other[1] + 21.0 * other[2] + 6.0 * other[3])
    far0 = 10.0 * mid[0] - 15.0 * mid[1] + 6.0 * mid[2]
    far1 = -10.0 * mid[0] + 25.0 * mid[1] - 21.0 * mid[2] + 6.0 * mid[3]
    p0 = sel(near, left0, far0) - (20.0 * own[0] + 12.0 * own[2])
    p1 = sel(near, left1, far1) - (20.0 * own[1] + 12.0 * own[3])
    if kernel == Filter.GAUSS:
        p0 = p0 + (10.0 * right[0] + 15.0 * right[1] + 6.0 * right[2])
        p1 = p1 + (10.0 * right[0] + 25.0 * right[1] + 21.0 * right[2] + 6.0 * right[3])
    return p0, p1


def _outer(near, own):
    p0 = 10.0 * near[0] - 15.0 * near[1] + 6.0 * near[2] - (20.0 * own[0] + 12.0 * own[2])
    p1 = (-10.0 * near[0] + 25.0 * near[1] - 21.0 * near[2] + 6.0 * near[3]
          - (20.0 * own[1] + 12.0 * own[3]))
    return p0, p1


def _axis(g, w, kernel):
    """psi^ of one axis at the offsets -1, 0, 1, 2 from floor, g = x - floor(x) in [0, 1)."""
    tiny = w <= TINY_W
    s = sel(tiny, 1.0, w)
    gc = 1.0 - g
    m = fmin(g, gc)
    if kernel == Filter.GAUSS:
        pg, eg = _tail(g, s)
        pc, ec = _tail(gc, s)
        po, eo = _tail(1.0 + g, s)
        poc, eoc = _tail(1.0 + gc, s)
        low = g <= gc
        rg = _ramps_gauss(-g, s, pg, eg)
        rc = _ramps_gauss(-gc, s, pc, ec)
        rm = _ramps_gauss(m, s, 1.0 - sel(low, pg, pc), sel(low, eg, ec))
        og = _ramps_gauss(-(1.0 + g), s, po, eo)
        oc = _ramps_gauss(-(1.0 + gc), s, poc, eoc)
    else:
        rg, rc, rm = _ramps(-g, s, kernel), _ramps(-gc, s, kernel), _ramps(m, s, kernel)
        og = oc = [lift(0.0)] * 4
    rg, rc, rm = _unblurred(-g, tiny, rg), _unblurred(-gc, tiny, rc), _unblurred(m, tiny, rm)
    og, oc = _unblurred(-(1.0 + g), tiny, og), _unblurred(-(1.0 + gc), tiny, oc)
    c4, c6 = PNOISE_MOMENTS[kernel]
    s0 = sel(tiny, 0.0, s)
    m2 = s0 * s0
    m4, m6 = c4 * (m2 * m2), c6 * (m2 * m2 * m2)
    a0, b0 = _outer(rg, og)
    a1, b1 = _inner(g, rg, rc, rm, og, kernel, m2, m4, m6)
    a2, b2 = _inner(gc, rc, rg, rm, oc, kernel, m2, m4, m6)
    a3, b3 = _outer(rc, oc)
    return [a0, a1, a2, a3], [-b0, sel(g > 0.0, -b1, b1), b2, b3]


def _atten(w, cap):
    return 1.0 / (1.0 + PNOISE_KAPPA * fmax(w - cap, 0.0))


def _bl_pnoise(x, y, ws, wt, kernel):
    cap = PNOISE_CAP[kernel]
    cx, cy = floor(x), floor(y)
    fx, fy = x - cx, y - cy
    ix, iy = _lattice(cx), _lattice(cy)
    a0, a1 = _axis(fx, fmin(ws, cap), kernel)
    b0, b1 = _axis(fy, fmin(wt, cap), kernel)
    acc = None
    grads = {}
    for di in range(4):
        row = _perm((ix + (di - 1)) & 255)
        for dj in range(4):
            gx, gy = _gradient(_perm(row + ((iy + (dj - 1)) & 255)))
            grads[di, dj] = gx, gy
            term = gx * (a1[di] * b0[dj]) + gy * (a0[di] * b1[dj])
            acc = term if acc is None else acc + term
    u, v = _fade(fx), _fade(fy)
    n00 = grads[1, 1][0] * fx + grads[1, 1][1] * fy
    n10 = grads[2, 1][0] * (fx - 1.0) + grads[2, 1][1] * fy
    n01 = grads[1, 2][0] * fx + grads[1, 2][1] * (fy - 1.0)
    n11 = grads[2, 2][0] * (fx - 1.0) + grads[2, 2][1] * (fy - 1.0)
    e0, e1 = n00 + u * (n10 - n00), n01 + u * (n11 - n01)
    exact = e0 + v * (e1 - e0)
    blurred = acc * (_atten(ws, cap) * _atten(wt, cap))
    return sel((ws <= TINY_W) & (wt <= TINY_W), exact, blurred)


for _kernel in KERNELS:
    function(f"clbl_bl_pnoise_{_kernel}", "x", "y", "ws", "wt",
             doc=f"pnoise convolved with the separable {_kernel} footprint (ws, wt)")(
        lambda x, y, ws, wt, k=_kernel: _bl_pnoise(x, y, ws, wt, k))
