"""Band-limited noise primitives: vector-argument twins of :mod:`clbl.bandlimit.primitives`.

``BLCall(prim, (p, w, ...))`` with p a vec2 and w its vec2 width (σ_s, σ_t) is lowered as one
call on all components (``vector_args``), not componentwise.  numpy float64 references here,
OpenCL in ``clbl/kernels/noise.cl``, GLSL in ``clbl/kernels/glsl/noise.glsl``.

Gabor (exact for the Gaussian footprint).  Per axis the kernel is a Gaussian envelope of
variance s0² = 1/(2πa²) times e^(ik x); convolving with N(0, σ²) multiplies its spectrum by
e^(−σ²ξ²/2), which gives again such a kernel (s² = s0² + σ²):

    (s0/s) · exp(−x²/(2s²)) · exp(i k' x) · exp(−k² σ² s0² / (2s²)),   k' = k s0²/s².

The footprint is separable, so the 2-D result is the product over s and t, whose real part is

    ĝ(x) = (s0²/(s_s s_t)) exp(−x_s²/2s_s² − x_t²/2s_t²) cos(k'_s x_s + k'_t x_t)
           · exp(−½ Σ_i k_i² σ_i² s0²/s_i²),   k = 2πF (cos ω, sin ω).

(For σ ≫ s0 the damping tends to exp(−2π²F²s0²), not to exp(−2π²F²σ²): a Gabor kernel has a
non-zero mean, and the blur then decays through the 1/s² magnitude.)  The envelope widens, so
the sum runs over cells up to ceil(4 s_i) away per axis, at most :data:`GABOR_MAX_CELLS`.
Measured against brute-force 2-D convolution: ≤ 2e-6 for σ ∈ [1e-3, 1] (tests/test_noise.py
asserts 1e-3 through the rule, 1e-5 here); the cap truncates beyond σ ≈ 1.45 (6e-4 at σ = 2,
where the filtered noise's std is 0.03).

Perlin: no exact rule.  pnoise_bl(p, w) = pnoise(p) · (1 − smoothstep(FADE_LO, FADE_HI,
max(σ_s, σ_t))).  Chosen by measurement against brute-force convolution (isotropic σ, RMSE over
points): the best per-σ scale of pnoise is ≈ exp(−(0.8πσ)²), and the best smoothstep ends
(0.02, 0.65) come within 5% of that Gaussian (total RMSE 0.039 vs 0.037) while returning pnoise
exactly for σ ≤ 0.02.  RMSE faded / unfiltered at σ = 0.1, 0.2, 0.3, 0.5, 0.7, 1:
0.017/0.027, 0.044/0.086, 0.059/0.150, 0.062/0.233, 0.049/0.268, 0.025/0.285.  The residual is
what no rescaling of pnoise(p) can remove (blurring changes the pattern, not only its
amplitude), so the rule is approximate by design; the same fade serves every kernel.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from clbl import noise as Z

KERNELS = ("gauss", "box", "tent")
GABOR_MAX_CELLS = 6
FADE_LO, FADE_HI = 0.02, 0.65
S0_SQ = 1.0 / (2.0 * math.pi * Z.BANDWIDTH ** 2)

#: (fn, kernel) → why a Gaussian form stands in for that kernel.
FALLBACKS = {
    ("gabor", "box"): "no closed form for box ∗ Gabor; the variance-matched Gaussian filter is used",
    ("gabor", "tent"): "no closed form for tent ∗ Gabor; the variance-matched Gaussian filter is used",
}


def _smoothstep(lo, hi, x):
    t = np.clip((x - lo) / (hi - lo), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def pnoise_fade(w):
    """Perlin attenuation for the footprint width max(σ_s, σ_t)."""
    return 1.0 - _smoothstep(FADE_LO, FADE_HI, w)


def pnoise_bl(p, w):
    """pnoise(p) faded towards its mean 0 as the footprint nears the wavelength (approximate)."""
    p, w = np.asarray(p, np.float64), np.asarray(w, np.float64)
    n = Z.pnoise(p.astype(np.float32)).astype(np.float64)
    return n * pnoise_fade(np.maximum(w[..., 0], w[..., 1]))


def gabor_bl(p, w, frequency, orientation):
    """Gabor noise convolved with the separable Gaussian footprint σ = w (exact up to truncation)."""
    p, w = np.broadcast_arrays(np.asarray(p, np.float64), np.asarray(w, np.float64))
    frequency = np.asarray(frequency, np.float64)
    orientation = np.asarray(orientation, np.float64)
    var_s, var_t = S0_SQ + w[..., 0] ** 2, S0_SQ + w[..., 1] ** 2
    k = 2.0 * math.pi * frequency
    ks, kt = k * np.cos(orientation), k * np.sin(orientation)
    amp = S0_SQ / np.sqrt(var_s * var_t) * np.exp(
        -0.5 * S0_SQ * (ks * ks * w[..., 0] ** 2 / var_s + kt * kt * w[..., 1] ** 2 / var_t))
    ks2, kt2 = ks * S0_SQ / var_s, kt * S0_SQ / var_t
    reach_s = np.minimum(np.ceil(4.0 * np.sqrt(var_s)), GABOR_MAX_CELLS)
    reach_t = np.minimum(np.ceil(4.0 * np.sqrt(var_t)), GABOR_MAX_CELLS)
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


@dataclass(frozen=True)
class NoisePrimitive:
    """A band-limited noise primitive: ``numpy(p, w, *scalars)``, p and w (..., 2)."""

    name: str
    fn: str
    kernel: str
    numpy: Callable
    cl_name: str
    cl_file: str = "noise.cl"
    extra_int_arg: bool = False
    vector_args: bool = True
    tolerance: float = 1e-3
    note: str = ""
    relative: bool = False


_NOTES = {
    "pnoise": "approximate by design: pnoise·(1 − smoothstep(0.02, 0.65, max σ)); RMSE against "
              "the brute-force blur ≤ 0.062 (unfiltered: up to 0.29); exactly pnoise for σ ≤ 0.02",
    "gabor": "exact Gaussian filter (≤ 2e-6 measured for σ ≤ 1); truncated beyond σ ≈ 1.45",
}
_NUMPY = {"pnoise": pnoise_bl, "gabor": gabor_bl}


def _make(fn: str, kernel: str) -> NoisePrimitive:
    # the Gaussian form serves every kernel: pnoise's fade is kernel-agnostic by design,
    # gabor's box/tent are the FALLBACKS above (variance-matched, so the blur is the same)
    note = _NOTES[fn] + (f"; {FALLBACKS[(fn, kernel)]}" if (fn, kernel) in FALLBACKS else "")
    return NoisePrimitive(f"{fn}_{kernel}", fn, kernel, _NUMPY[fn], f"clbl_bl_{fn}", note=note)


NOISE_PRIMITIVES = {f"{fn}_{k}": _make(fn, k) for fn in ("pnoise", "gabor") for k in KERNELS}
