"""Band-limited noise primitives: vector-argument twins of :mod:`clbl.bandlimit.primitives`.

``BLCall(prim, (p, w, ...))`` with p a vec2 and w its vec2 width (σ_s, σ_t) is lowered as one
call on all components (``vector_args``), not componentwise.  numpy float64 references here;
OpenCL lanes in ``clbl/kernels/noise.cl`` (Gabor) and ``clbl/kernels/bl_pnoise.cl`` (Perlin)
(included only where a shader uses them; clbl/codegen/opencl.py HAND_WRITTEN_NOISE); the plain
pnoise on OpenCL, and everything on GLSL, HLSL and WGSL, from the device library's one
description (clbl/library/noise.py).

Gabor (exact for the Gaussian footprint).  Per axis the kernel is a Gaussian envelope of
variance s0² = 1/(2πa²) times e^(ik x); convolving with N(0, σ²) multiplies its spectrum by
e^(−σ²ξ²/2), which gives again such a kernel (s² = s0² + σ²):

    (s0/s) · exp(−x²/(2s²)) · exp(i k' x) · exp(−k² σ² s0² / (2s²)),   k' = k s0²/s².

The footprint is separable, so the 2-D result is the product over s and t, whose real part is

    ĝ(x) = (s0²/(s_s s_t)) exp(−x_s²/2s_s² − x_t²/2s_t²) cos(k'_s x_s + k'_t x_t)
           · exp(−½ Σ_i k_i² σ_i² s0²/s_i²),   k = 2πF (cos ω, sin ω).

(For σ ≫ s0 the damping tends to exp(−2π²F²s0²), not to exp(−2π²F²σ²): a Gabor kernel has a
non-zero mean, and the blur then decays through the 1/s² magnitude.)  The envelope widens, so
the sum runs over cells up to ceil(4 s_i) away per axis.  Measured against brute-force 2-D
convolution: ≤ 2e-6 for σ ∈ [1e-3, 1] (tests/test_noise.py).

Cost cap: the cells summed grow like s², and rows far from the camera would pay 13×13 cells
for noise of small amplitude.  So the rule sums at most :data:`GABOR_MAX_CELLS` cells away
(envelope variance capped at :data:`GABOR_VAR_CAP`, exact for σ ≤ 0.47) and beyond it rescales
the capped sum to the exact filtered noise's standard deviation (∝ a·√(s_s s_t (1 + e^(−Σk'²s²))),
:func:`_gabor_var`).  The variance stays right (within 3%), the pattern drifts: RMSE / std
0.2–0.3 at σ = 0.6, 0.7–0.8 at σ = 1 (0 would give 1).  ``max_cells`` lifts the cap.

Perlin (exact for every kernel up to a cap).  With the quintic fade F(t) = 6t⁵ − 15t⁴ + 10t³,
ψ0(t) = 1 − F(|t|) and ψ1(t) = t·ψ0(t) on |t| < 1 (0 outside), the improved Perlin noise of
clbl/noise.py is exactly (no scaling; g_ij = GRAD[h & 7] of corner (i, j), h = P[P[i] + j])

    n(x, y) = Σ_ij g_ij.x · ψ1(x − i) ψ0(y − j) + g_ij.y · ψ0(x − i) ψ1(y − j)

(its lerps weight corner (i, j) by ψ0(x − i) ψ0(y − j), as F(1 − t) = 1 − F(t)).  Every term is
separable, so the separable footprint K_σs(x) K_σt(y) gives the same sum with each ψk replaced
by its 1-D blur ψ̂k = ψk ∗ K (:func:`pnoise_psi`; support |t| < 1 + h, h the kernel's
half-width).  ψ̂ is evaluated at u = −|t| ≤ 0 (ψ0 is even, ψ1 odd) in the truncated-power basis
of clbl/bandlimit/primitives.py, through the kernel's ramps R_j(u) = E[(u − e)₊^j], j = 3..6
(box, tent: local piecewise polynomials, the moments right of the support; Gaussian: partial
moments of N(u, σ²), R_j = u R_(j−1) + (j − 1) σ² R_(j−2) from Φ and φ):

    u ≤ −½:  ψ̂ = Σ A_j R_j(u + 1)          + Σ Z_j R_j(u) + Σ C_j R_j(u − 1)
    u > −½:  ψ̂ = L̂(u) + Σ B_j R_j(−1 − u) + Σ Z_j R_j(u) + Σ C_j R_j(u − 1)

A_j expand the piece F(u + 1) of [−1, 0] from its breakpoint −1; L is the same piece as a
polynomial in u, L̂ = Σ_k m_k L⁽ᵏ⁾/k! its blur by the kernel's moments and B_j its removal left
of −1; Z_j is the jump of the pieces at 0 and C_j the removal right of +1 (ψ0: A = 10, −15, 6;
Z = −20u₊³ − 12u₊⁵; C = 10, 15, 6).  Both branches are exact for every σ; the split keeps every
ramp argument ≤ ½ and every term small where ψ̂ is, so float32 does not cancel as w → 0 (there
R_j(u) → u₊^j and the moments vanish: ψ̂ → ψ).  Where w ≤ 1e-7 on both axes the rule returns
pnoise(p) itself.

The lattice sum runs over the 4×4 corners at offsets −1..2 from floor(p) (|t| < 2 per axis):
exact while h ≤ 1 cell, so :data:`PNOISE_CAP`, the largest σ per axis, is 1/√3 for the box and
1/√6 for the tent; for the Gaussian the corners at |t| ≥ 2 are dropped, which costs 3e-7 at
σ = 0.25, 9e-6 at its cap 0.3 and would cost 8e-5 at 0.35.  Three corners per axis would cap
at h = ½ and, attenuated beyond, miss the exact blur by RMSE up to 0.058 (box) between the two
caps; 16 corners cost 1.9–3.3x plain pnoise per call (bl_pnoise.cl).  Beyond the cap σ is
clamped to it and the result multiplied per axis by a(σ) = 1/(1 + κ(σ − cap)),
κ = :data:`PNOISE_KAPPA` = 2.1, which tends to the mean 0 (κ minimizes the squared error
against the exact blur over footprints up to 6 caps per axis; per-kernel optima 2.0–2.2).

Measured against brute-force 2-D convolution of numpy pnoise (Gauss–Legendre quadrature split
at the lattice lines and the kernel's kinks, exact for box and tent; tests/test_noise.py), max
|error| for σ ∈ [1e-3, cap] per axis, anisotropic included: box, tent ≤ 1.4e-7 (pnoise's own
float32 rounding), Gaussian ≤ 2.3e-7 up to σ = 0.21 and 6.5e-6 at the cap.  Beyond the cap the
rule is approximate (blurring changes the pattern, not only its amplitude).  RMSE against the
exact blur, this rule / the former fade pnoise·(1 − smoothstep(0.02, 0.65, max σ)) / the
mean 0 (= the blurred noise's RMS), over 3000 points:

    σ (s, t) in caps   Gaussian               box                    tent
    (1, 1)             0      / .057 / .153   0      / .061 / .063   0      / .064 / .106
    (1.25, 1.25)       .020   / .060 / .122   .024   / .046 / .046   .019   / .060 / .077
    (1.5, 1.5)         .029   / .060 / .098   .030   / .035 / .035   .026   / .057 / .058
    (2, 2)             .035   / .062 / .065   .025   / .022 / .022   .025   / .035 / .035
    (4, 4)             .020   / .019 / .019   .008   / .008 / .008   .010   / .009 / .009
    (2, 0.1)           .059   / .144 / .148   .070   / .102 / .102   .059   / .122 / .122
    (4, 0.1)           .073   / .102 / .102   .061   / .071 / .071   .063   / .085 / .085
    (1, 3)             .052   / .082 / .082   .029   / .029 / .029   .036   / .050 / .050

(the former fade's RMSE inside the caps: 0.017 at σ = 0.1, 0.044 at 0.2, 0.059 at 0.3.)
The OpenCL lanes (clbl/kernels/bl_pnoise.cl) and the library's print (clbl/library/noise.py)
agree with this reference to ≤ 2.4e-6.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from clbl import noise as Z
from clbl.bandlimit.primitives import Primitive
from clbl.ir.evaluate import BL_PRIMITIVES
from clbl.library.spec import (GABOR_MAX_CELLS, GABOR_VAR_CAP, KERNELS, PNOISE_CAP,  # noqa: F401
                               NOISE_FNS, PNOISE_KAPPA, PNOISE_MOMENTS, PNOISE_SPLIT, SQRT3,
                               SQRT6, TINY_W, Filter, primitive_name)

S0_SQ = 1.0 / (2.0 * math.pi * Z.BANDWIDTH ** 2)

#: (fn, kernel) → why a Gaussian form stands in for that kernel.
FALLBACKS = {
    ("gabor", "box"): "no closed form for box ∗ Gabor; the variance-matched Gaussian filter is used",
    ("gabor", "tent"): "no closed form for tent ∗ Gabor; the variance-matched Gaussian filter is used",
}

# ---- Perlin: pnoise convolved with the separable footprint --------------------------------

PNOISE_OFFSETS = (-1, 0, 1, 2)  # corner offsets per axis from floor(p)
_MOMENTS = PNOISE_MOMENTS
# ψ0, ψ1 in the truncated-power basis on u ≤ 0, coefficients of R_3..R_6 (module docstring)
_FAR = ((10.0, -15.0, 6.0, 0.0), (-10.0, 25.0, -21.0, 6.0))  # A_j: F(s), (s − 1)F(s), s = u + 1
_LEFT = ((10.0, 15.0, 6.0, 0.0), (-10.0, -25.0, -21.0, -6.0))  # B_j: −L left of −1
_ZERO = ((-20.0, 0.0, -12.0, 0.0), (0.0, -20.0, 0.0, -12.0))  # Z_j: jump of the pieces at 0
_RIGHT = ((10.0, 15.0, 6.0, 0.0), (10.0, 25.0, 21.0, 6.0))  # C_j: removal right of +1
_erfc = np.vectorize(math.erfc, otypes=[np.float64])


def pnoise_moments(w, kernel: str):
    """(m2, m4, m6) of the kernel with standard deviation w."""
    c4, c6 = _MOMENTS[kernel]
    w2 = w * w
    return w2, c4 * w2 * w2, c6 * w2 * w2 * w2


def pnoise_ramps(u, w, kernel: str):
    """[R_3, R_4, R_5, R_6](u), R_j(u) = E[(u − e)₊^j], for w > 0 (any u)."""
    if kernel == Filter.GAUSS:
        z = u / w
        r = [0.5 * _erfc(-z / math.sqrt(2.0))]
        r.append(u * r[0] + w * np.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi))
        for j in range(2, 7):
            r.append(u * r[j - 1] + (j - 1) * w * w * r[j - 2])
        return r[3:]
    h = (SQRT3 if kernel == Filter.BOX else SQRT6) * w
    m2, m4, m6 = pnoise_moments(w, kernel)
    u2 = u * u
    beyond = (u2 * u + 3.0 * u * m2, u2 * u2 + 6.0 * u2 * m2 + m4,
              u2 * u2 * u + 10.0 * u2 * u * m2 + 5.0 * u * m4,
              u2 * u2 * u2 + 15.0 * u2 * u2 * m2 + 15.0 * u2 * m4 + m6)  # E[(u − e)^j]
    out = []
    for j, poly in zip(range(3, 7), beyond):
        if kernel == Filter.BOX:
            inside = (u + h) ** (j + 1) / (2.0 * (j + 1) * h)
        else:
            inside = ((u + h) ** (j + 2) - 2.0 * np.maximum(u, 0.0) ** (j + 2)) / ((j + 1) * (j + 2) * h * h)
        out.append(np.where(u <= -h, 0.0, np.where(u < h, inside, poly)))
    return out


def _near_poly(u, m2, m4, m6):
    """L̂0, L̂1: the pieces L0 = 1 + 10u³ + 15u⁴ + 6u⁵ and L1 = u·L0 blurred by the moments."""
    u2 = u * u
    l0 = (1.0 + u2 * u * (10.0 + u * (15.0 + 6.0 * u)) + m2 * u * (30.0 + u * (90.0 + 60.0 * u))
          + m4 * (15.0 + 30.0 * u))
    l1 = (u + u2 * u2 * (10.0 + u * (15.0 + 6.0 * u)) + m2 * u2 * (60.0 + u * (150.0 + 90.0 * u))
          + m4 * (10.0 + u * (75.0 + 90.0 * u)) + 6.0 * m6)
    return l0, l1


def pnoise_psi(t, w, kernel: str):
    """(ψ̂0(t), ψ̂1(t)) for |t| < 2 and w ≤ the cap: ψ0 = 1 − F(|t|), ψ1 = tψ0 blurred by the
    kernel (the two branches of the module docstring); ψ itself where w ≤ 1e-7."""
    t, w = np.broadcast_arrays(np.asarray(t, np.float64), np.asarray(w, np.float64))
    tiny = w <= TINY_W
    s = np.where(tiny, 1.0, w)
    u = -np.abs(t)
    near = u > PNOISE_SPLIT
    q = np.where(near, -(u + 1.0), u + 1.0)
    rq, ru, rr = (pnoise_ramps(v, s, kernel) for v in (q, u, u - 1.0))
    rq = [np.where(tiny, np.maximum(q, 0.0) ** j, r) for j, r in zip(range(3, 7), rq)]
    ru = [np.where(tiny, np.maximum(u, 0.0) ** j, r) for j, r in zip(range(3, 7), ru)]
    rr = [np.where(tiny, 0.0, r) for r in rr]
    lhat = _near_poly(u, *pnoise_moments(np.where(tiny, 0.0, s), kernel))
    psi = []
    for k in (0, 1):
        far = sum(c * r for c, r in zip(_FAR[k], rq))
        left = lhat[k] + sum(c * r for c, r in zip(_LEFT[k], rq))
        psi.append(np.where(near, left, far) + sum(c * r for c, r in zip(_ZERO[k], ru))
                   + sum(c * r for c, r in zip(_RIGHT[k], rr)))
    return psi[0], np.where(t > 0.0, -psi[1], psi[1])  # ψ̂0 even, ψ̂1 odd


def pnoise_attenuation(w, kernel: str):
    """a(σ) = 1/(1 + κ(σ − cap)) beyond the cap, 1 below it."""
    return 1.0 / (1.0 + PNOISE_KAPPA * np.fmax(w - PNOISE_CAP[kernel], 0.0))


def _lattice(c):
    """floor(p) as lattice ints, clamped like the device's clbl_lattice (NaN → 0)."""
    return np.where(np.isnan(c), 0.0, np.clip(c, -1073741824.0, 1073741824.0)).astype(np.int64)


def pnoise_bl(p, w, kernel: str):
    """pnoise(p) convolved with the separable footprint of widths w = (σ_s, σ_t), p and w (..., 2):
    exact up to :data:`PNOISE_CAP` per axis, attenuated beyond it; pnoise(p) where both w ≤ 1e-7."""
    p, w = np.broadcast_arrays(np.asarray(p, np.float64), np.asarray(w, np.float64))
    x, y = p[..., 0].astype(np.float32), p[..., 1].astype(np.float32)
    cx, cy = np.floor(x), np.floor(y)
    fx, fy = (x - cx).astype(np.float64), (y - cy).astype(np.float64)
    ix, iy = _lattice(cx), _lattice(cy)
    cap = PNOISE_CAP[kernel]
    ws, wt = w[..., 0], w[..., 1]
    a = [pnoise_psi(fx - d, np.fmin(ws, cap), kernel) for d in PNOISE_OFFSETS]
    b = [pnoise_psi(fy - d, np.fmin(wt, cap), kernel) for d in PNOISE_OFFSETS]
    acc = np.zeros(fx.shape)
    for (a0, a1), di in zip(a, PNOISE_OFFSETS):
        row = Z._P[(ix + di) & 255]
        for (b0, b1), dj in zip(b, PNOISE_OFFSETS):
            h = Z._P[row + ((iy + dj) & 255)] & 7
            acc = acc + Z._GX[h] * a1 * b0 + Z._GY[h] * a0 * b1
    out = acc * pnoise_attenuation(ws, kernel) * pnoise_attenuation(wt, kernel)
    exact = (ws <= TINY_W) & (wt <= TINY_W)
    return np.where(exact, Z.pnoise(np.stack([x, y], -1)).astype(np.float64), out)


def _gabor_var(var_s, var_t, ks, kt):
    """Variance of Gabor noise filtered to envelope variances (var_s, var_t), up to a constant:
    ∫ env² cos²(k'·x) ∝ s_s s_t (1 + exp(−(k'_s² s_s² + k'_t² s_t²))), k' = k s0²/s²."""
    kps, kpt = ks * S0_SQ / var_s, kt * S0_SQ / var_t
    return np.sqrt(var_s * var_t) * (1.0 + np.exp(-(kps * kps * var_s + kpt * kpt * var_t)))


def gabor_bl(p, w, frequency, orientation, max_cells: int = GABOR_MAX_CELLS):
    """Gabor noise convolved with the separable Gaussian footprint σ = w: exact while the
    envelope's reach fits ``max_cells``, variance-matched beyond (see the module docstring)."""
    p, w = np.broadcast_arrays(np.asarray(p, np.float64), np.asarray(w, np.float64))
    frequency = np.asarray(frequency, np.float64)
    orientation = np.asarray(orientation, np.float64)
    var_s, var_t = S0_SQ + w[..., 0] ** 2, S0_SQ + w[..., 1] ** 2
    k = 2.0 * math.pi * frequency
    ks, kt = k * np.cos(orientation), k * np.sin(orientation)
    amp = S0_SQ / np.sqrt(var_s * var_t) * np.exp(
        -0.5 * S0_SQ * (ks * ks * w[..., 0] ** 2 / var_s + kt * kt * w[..., 1] ** 2 / var_t))
    # beyond the cap: the kernels of the widest exact envelope, rescaled to the exact std
    cap = (max_cells / 4.0) ** 2
    cap_s, cap_t = np.minimum(var_s, cap), np.minimum(var_t, cap)
    amp = amp * np.sqrt(_gabor_var(var_s, var_t, ks, kt) / _gabor_var(cap_s, cap_t, ks, kt))
    var_s, var_t = cap_s, cap_t
    ks2, kt2 = ks * S0_SQ / var_s, kt * S0_SQ / var_t
    reach_s = np.ceil(4.0 * np.sqrt(var_s))
    reach_t = np.ceil(4.0 * np.sqrt(var_t))
    x, y = p[..., 0].astype(np.float32), p[..., 1].astype(np.float32)
    cx, cy = np.floor(x), np.floor(y)
    fx, fy = (x - cx).astype(np.float64), (y - cy).astype(np.float64)
    ix, iy = cx.astype(np.int32), cy.astype(np.int32)
    acc = np.zeros(np.broadcast(fx, amp).shape)
    top = int(max(reach_s.max(initial=1), reach_t.max(initial=1)))
    for dj in range(-top, top + 1):
        for di in range(-top, top + 1):
            live = (abs(di) <= reach_s) & (abs(dj) <= reach_t)
            if not np.any(live):
                continue
            for ux, uy, wt in Z.impulses(ix + di, iy + dj):
                dx, dy = fx - (di + ux.astype(np.float64)), fy - (dj + uy.astype(np.float64))
                env = np.exp(-0.5 * (dx * dx / var_s + dy * dy / var_t))
                acc = acc + np.where(live, wt * env * np.cos(ks2 * dx + kt2 * dy), 0.0)
    return acc * amp * Z.gabor_norm(frequency.astype(np.float32)).astype(np.float64)


_NOTES = {
    "pnoise": "exact convolution with the separable kernel (≤ 2e-7 measured; Gaussian 4e-5 at the "
              "cap) up to σ = PNOISE_CAP per axis (box 1/√3, tent 1/√6, Gaussian 0.3); beyond it "
              "σ is clamped and the result attenuated by 1/(1 + 2.1(σ − cap)) per axis (approximate)",
    "gabor": "exact Gaussian filter (≤ 2e-6 measured) for σ ≤ 0.47; wider, the capped sum "
             "rescaled to the exact std (RMSE / std 0.2–0.3 at σ = 0.6, 0.7–0.8 at σ = 1)",
}


def _pnoise_numpy(kernel: str) -> Callable:
    def numpy(p, w):
        return pnoise_bl(p, w, kernel)
    return numpy


def _make(fn: str, kernel: str) -> Primitive:
    """A noise primitive: ``numpy(p, w, *scalars)`` with p and w (..., 2), called once on all
    components (``vector_args``).  gabor: the Gaussian form serves box and tent too (FALLBACKS:
    variance-matched, the same blur); pnoise: one exact form per kernel.  The device function
    (:meth:`Primitive.device_name`) is clbl/library/noise.py's."""
    note = _NOTES[fn] + (f"; {FALLBACKS[(fn, kernel)]}" if (fn, kernel) in FALLBACKS else "")
    numpy = _pnoise_numpy(kernel) if fn == "pnoise" else gabor_bl
    return Primitive(primitive_name(fn, kernel), fn, kernel, numpy, vector_args=True, tolerance=1e-3,
                     note=note)


NOISE_PRIMITIVES = {primitive_name(fn, k): _make(fn, k) for fn in NOISE_FNS for k in KERNELS}
BL_PRIMITIVES.update(NOISE_PRIMITIVES)  # what the IR evaluator computes a BLCall of them with
