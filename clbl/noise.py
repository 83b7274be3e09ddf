"""Noise builtins: improved Perlin noise (``pnoise``) and sparse-convolution Gabor noise
(``gabor``), numpy float32 references plus the constants their device code shares.

Both take p with the component axis last (vec2).  The permutation table :data:`PERM` is made
here once, by a Fisher–Yates shuffle driven by a fixed 32-bit LCG (no dependence on numpy's
generators), and emitted into OpenCL ``__constant`` by :func:`opencl_table` and, as a table of
the device library (clbl/library/noise.py), into every shading language; the device code
(``clbl/kernels/noise.cl`` on OpenCL lanes, clbl/library/noise.py elsewhere) performs the same
float32 operations in the same order.

Gabor noise (Lagae et al. 2009): every unit cell holds :data:`IMPULSES` impulses whose
positions (uniform in the cell) and weights (±1) come from a 32-bit LCG seeded by an integer
hash of the cell; the kernel is g(x) = exp(−π a² |x|²) cos(2π F x·(cos ω, sin ω)) with
a = :data:`BANDWIDTH`, negligible (exp(−π a²) ≈ 3e-9) beyond one cell, so the 3×3 cells around
p suffice.  The sum is scaled by 1/√(K ∫g²) = 1/√(K (1 + exp(−2πF²/a²)) / (4a²)), unit variance.
"""

from __future__ import annotations

import math

import numpy as np

f32 = np.float32
IMPULSES = 4  # per unit cell
BANDWIDTH = 2.5  # a


def _make_perm(seed: int = 2002) -> list[int]:
    state, perm = seed, list(range(256))
    for i in range(255, 0, -1):
        state = (state * 1664525 + 1013904223) & 0xFFFFFFFF
        j = (state >> 8) % (i + 1)
        perm[i], perm[j] = perm[j], perm[i]
    return perm


PERM = _make_perm()
_P = np.array(PERM + PERM, np.int32)  # doubled so P[P[x] + y + 1] never wraps
# gradient h & 7: the four diagonals, then the four axes
GRAD_X = (1, -1, 1, -1, 1, -1, 0, 0)
GRAD_Y = (1, 1, -1, -1, 0, 0, 1, -1)
_GX, _GY = np.array(GRAD_X, np.float32), np.array(GRAD_Y, np.float32)


def opencl_table() -> str:
    rows = ", ".join(map(str, PERM + PERM))
    return f"__constant int clbl_perm[512] = {{{rows}}};\n"


# ---- Perlin ------------------------------------------------------------------------------

def fade(t):
    """6t⁵ − 15t⁴ + 10t³ (Horner, as on the device)."""
    return t * t * t * (t * (t * f32(6) - f32(15)) + f32(10))


def _grad(h, dx, dy):
    h = h & 7
    return _GX[h] * dx + _GY[h] * dy


def _lerp(a, b, t):
    return a + t * (b - a)


def pnoise(p):
    """Improved Perlin noise at p (..., 2), float32, in about [−1, 1], mean 0."""
    p = np.asarray(p, np.float32)
    x, y = p[..., 0], p[..., 1]
    fx0, fy0 = np.floor(x), np.floor(y)
    dx, dy = x - fx0, y - fy0
    ix, iy = fx0.astype(np.int32) & 255, fy0.astype(np.int32) & 255
    a, b = _P[ix] + iy, _P[ix + 1] + iy
    u, v = fade(dx), fade(dy)
    one = f32(1)
    n00, n10 = _grad(_P[a], dx, dy), _grad(_P[b], dx - one, dy)
    n01, n11 = _grad(_P[a + 1], dx, dy - one), _grad(_P[b + 1], dx - one, dy - one)
    return _lerp(_lerp(n00, n10, u), _lerp(n01, n11, u), v).astype(np.float32)


# ---- Gabor ---------------------------------------------------------------------------------

def cell_hash(ci, cj):
    """32-bit integer hash of a cell (uint32 wrap-around, as on the device)."""
    with np.errstate(over="ignore"):
        h = (np.asarray(ci).astype(np.uint32) * np.uint32(73856093)) ^ (
            np.asarray(cj).astype(np.uint32) * np.uint32(19349663))
        h = h ^ (h >> np.uint32(16))
        h = h * np.uint32(0x7FEB352D)
        h = h ^ (h >> np.uint32(15))
        h = h * np.uint32(0x846CA68B)
        return h ^ (h >> np.uint32(16))


def lcg(s):
    with np.errstate(over="ignore"):
        return s * np.uint32(1664525) + np.uint32(1013904223)


def _uniform(s):
    return (s >> np.uint32(8)).astype(np.float32) * f32(1.0 / 16777216.0)


def impulses(ci, cj):
    """The cell's impulses: [(ux, uy, weight)] * IMPULSES, positions relative to the cell."""
    s = cell_hash(ci, cj)
    out = []
    for _ in range(IMPULSES):
        s = lcg(s)
        ux = _uniform(s)
        s = lcg(s)
        uy = _uniform(s)
        s = lcg(s)
        out.append((ux, uy, np.where((s >> np.uint32(31)) != 0, f32(1), f32(-1))))
    return out


def gabor_norm(frequency):
    """1/√(K ∫g²): unit variance of the sparse convolution (Poisson-style estimate)."""
    a2 = f32(BANDWIDTH * BANDWIDTH)
    e = np.exp(f32(-2 * math.pi) * frequency * frequency / a2)
    return f32(1) / np.sqrt(f32(IMPULSES) * (f32(1) + e) / (f32(4) * a2))


def gabor(p, frequency, orientation):
    """Gabor noise at p (..., 2), float32, about unit variance."""
    p = np.asarray(p, np.float32)
    frequency = np.asarray(frequency, np.float32)
    orientation = np.asarray(orientation, np.float32)
    x, y = p[..., 0], p[..., 1]
    cx, cy = np.floor(x), np.floor(y)
    fx, fy = x - cx, y - cy
    ix, iy = cx.astype(np.int32), cy.astype(np.int32)
    k = f32(2 * math.pi) * frequency
    ks, kt = k * np.cos(orientation), k * np.sin(orientation)
    pa2 = f32(math.pi * BANDWIDTH * BANDWIDTH)
    acc = np.zeros(np.broadcast(x, ks).shape, np.float32)
    for dj in (-1, 0, 1):
        for di in (-1, 0, 1):
            for ux, uy, wt in impulses(ix + di, iy + dj):
                dx, dy = fx - (f32(di) + ux), fy - (f32(dj) + uy)
                env = np.exp(-(pa2 * (dx * dx) + pa2 * (dy * dy)))
                acc = acc + wt * env * np.cos(ks * dx + kt * dy)
    return (acc * gabor_norm(frequency)).astype(np.float32)
