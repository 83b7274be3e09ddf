"""Deterministic sample patterns for supersampling with a Gaussian pixel filter.

A pattern is a digit-scrambled Hammersley point set in [0,1)²: the first
coordinate is (i + j)/n with a seed-dependent shift j, the second the base-2
radical inverse of i XOR-ed with seed-dependent bits. Both coordinates stay
stratified for any n, and different seeds give different point sets, so the
ground truth, the baseline and the fitting reference never share samples.

Each pixel shifts the pattern toroidally by (sx, sy) drawn from a uint32 hash
of (seed, pixel index), so neighbouring pixels do not alias against the same
points. ``scene.cl`` implements the same hash bit for bit (``clbl_hash``); the
shifted points are the float32 sum p + s wrapped once into [0,1), also bit for
bit. Box–Muller then maps (u1, u2) to Gaussian offsets in pixels:
σ_px·sqrt(−2 ln max(u1, 2⁻²⁴))·(cos 2πu2, sin 2πu2); only that last step
differs between numpy and OpenCL, by float32 rounding of log/sin/cos.

All points are multiples of 2⁻²⁴, hence exact in float32 and strictly below 1.

How a pixel's samples are drawn is the sampling *mode* (``MODES``; docs/sampling.md):

- ``shift``: the toroidal shift above, then Box–Muller per sample on the device (the
  ground truth and the fitting reference);
- ``rotate``: Gaussian offsets computed once on the host (float64 Box–Muller of the pattern),
  rotated per pixel (``pixel_rotations``, a few flops per pixel): an isotropic Gaussian is
  rotation invariant, so each pixel still integrates the filter without bias;
- ``fixed``: the same host offsets for every pixel, as MSAA does;
- ``random``: independent uniforms per sample from the hash (no stratification: the
  paper's 16-spp protocol), Box–Muller per sample.
"""

from __future__ import annotations

import numpy as np

#: Named seeds per purpose (distinct so that their sample sets are independent).
SEEDS = {
    "ground_truth": 0x6A09E667,
    "baseline": 0xBB67AE85,
    "fitting": 0x3C6EF372,
    # a second fitting reference: the two differ by their sampling noise alone
    "fitting_twin": 0xA54FF53A,
}

#: Sampling modes, with their codes in render.cl (CLBL_SS_*).
MODES = {"shift": 0, "rotate": 1, "fixed": 2, "random": 3}
#: Kinds of n-spp baseline (``protocol.baseline``) and the sampling mode each renders with;
#: the ground truth keeps the shifted pattern (docs/sampling.md).
BASELINES = {"stratified": "rotate", "random": "random"}
#: Modes whose pattern buffer holds host-computed offsets (pixels) rather than uniforms.
HOST_OFFSETS = ("rotate", "fixed")

#: Smallest u1 fed to the logarithm: the lattice spacing 2⁻²⁴ (radius ≤ 5.77 σ_px).
U_TINY = np.float32(2.0**-24)

_MASK = 0xFFFFFFFF
_TO_UNIT = 2.0**-24


def _u32(v) -> np.ndarray:
    return np.atleast_1d(np.asarray(v, dtype=np.int64) & _MASK).astype(np.uint32)


def pcg_u32(v) -> np.ndarray:
    """PCG-RXS-M-XS 32-bit output permutation (uint32 wraparound), elementwise."""
    v = _u32(v)
    with np.errstate(over="ignore"):
        state = v * np.uint32(747796405) + np.uint32(2891336453)
        word = ((state >> ((state >> np.uint32(28)) + np.uint32(4))) ^ state) * np.uint32(277803737)
    return (word >> np.uint32(22)) ^ word


def hash_u32(seed, pixel) -> np.ndarray:
    """The per-pixel hash, ``pcg(pixel + pcg(seed))``; equals ``clbl_hash`` in scene.cl."""
    seed, pixel = np.broadcast_arrays(_u32(seed), _u32(pixel))
    with np.errstate(over="ignore"):
        return pcg_u32(pixel + pcg_u32(seed))


def _unit(bits: np.ndarray) -> np.ndarray:
    """Top 24 bits of a uint32 as a float32 in [0, 1), exactly."""
    return ((bits >> np.uint32(8)).astype(np.float64) * _TO_UNIT).astype(np.float32)


def _reverse_bits(i: np.ndarray) -> np.ndarray:
    out = np.zeros_like(i, dtype=np.uint32)
    for b in range(32):
        out |= ((i >> np.uint32(b)) & np.uint32(1)) << np.uint32(31 - b)
    return out


def sample_pattern(n: int, seed: int) -> np.ndarray:
    """``n`` scrambled Hammersley points in [0,1)², shape (n, 2) float32."""
    if int(n) < 1:
        raise ValueError(f"sample_pattern needs n >= 1, got {n}")
    n = int(n)
    i = np.arange(n, dtype=np.uint32)
    shift = float(_unit(pcg_u32(seed ^ 0x2545F491))[0])
    scramble = pcg_u32(seed ^ 0x9E3779B9)[0]
    # Floor to the 2^-24 lattice so the float32 value stays exact and below 1.
    u1 = np.floor((i + shift) / n * 2**24) * _TO_UNIT
    u2 = _unit(_reverse_bits(i) ^ scramble)
    return np.stack([u1.astype(np.float32), u2], axis=1)


def pixel_shifts(seed: int, pixel_index) -> np.ndarray:
    """Toroidal shift (sx, sy) per pixel index, shape (m, 2) float32 (``clbl_pixel_shift``)."""
    h1 = hash_u32(seed, pixel_index)
    return np.stack([_unit(h1), _unit(pcg_u32(h1))], axis=1)


def shifted_pattern(pattern: np.ndarray, seed: int, pixel_index) -> np.ndarray:
    """Per-pixel shifted points, shape (m, n, 2) float32, wrapped into [0, 1)."""
    u = np.asarray(pattern, np.float32)[None] + pixel_shifts(seed, pixel_index)[:, None]
    # p + s < 2, so one subtraction wraps it, exactly (Sterbenz) as on the device.
    return np.where(u >= np.float32(1), u - np.float32(1), u)


def gauss_offset(u1, u2, sigma_px: float) -> np.ndarray:
    """Box–Muller: uniforms to Gaussian offsets in pixels, shape (..., 2) float32."""
    u1 = np.maximum(np.asarray(u1, np.float32), U_TINY).astype(np.float64)
    u2 = np.asarray(u2, np.float32).astype(np.float64)
    radius = sigma_px * np.sqrt(-2.0 * np.log(u1))
    angle = 2.0 * np.pi * u2
    return np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1).astype(np.float32)


def host_offsets(pattern: np.ndarray, sigma_px: float) -> np.ndarray:
    """The pattern's Gaussian offsets in pixels, shape (n, 2) float32: what the ``rotate`` and
    ``fixed`` modes read instead of uniforms.

    Box–Muller in float64, then moment-matched: the n points are centred and whitened to the
    filter's covariance σ²·I exactly.  A shifted pattern averages to the filter over pixels,
    but one fixed point set does not: the 16-point baseline pattern's mean squared radius was
    1.25 × 2σ² (the stratum next to u1 = 0 draws a long radius), a filter 12% wider than the
    ground truth's on every pixel.  A set too small to whiten (collinear points) is only
    centred and scaled to the mean squared radius 2σ²."""
    d = gauss_offset(pattern[:, 0], pattern[:, 1], 1.0).astype(np.float64)
    d = d - d.mean(axis=0)
    cov = d.T @ d / len(d)
    eigval, eigvec = np.linalg.eigh(cov)
    if eigval.min() > 1e-6 * max(eigval.max(), 1e-300):
        d = d @ (eigvec @ np.diag(eigval**-0.5) @ eigvec.T)
    else:
        d = d * np.sqrt(2.0 / max((d * d).sum(axis=1).mean(), 1e-300))
    return (sigma_px * d).astype(np.float32)


def pixel_rotations(seed: int, pixel_index) -> tuple[np.ndarray, np.ndarray]:
    """The ``rotate`` mode's (cos, sin) per pixel: the direction of the pixel's shift minus ½
    (no trigonometry on the device; any rotation keeps an isotropic Gaussian unbiased, so the
    angles need not be uniform, only different between neighbours)."""
    shift = pixel_shifts(seed, np.atleast_1d(pixel_index)).astype(np.float64) - 0.5
    r = np.hypot(shift[:, 0], shift[:, 1])
    ok = r * r > 1e-12
    r = np.where(ok, r, 1.0)
    return np.where(ok, shift[:, 0] / r, 1.0), np.where(ok, shift[:, 1] / r, 0.0)


def random_uniforms(seed: int, pixel_index, n: int) -> np.ndarray:
    """The ``random`` mode's independent uniforms, shape (m, n, 2) float32: sample k of pixel
    p takes the top 24 bits of h_k = pcg(hash(seed, p) + k) and of pcg(h_k)."""
    h = hash_u32(seed, pixel_index)[:, None].astype(np.int64) + np.arange(n)[None]
    h1 = pcg_u32(h.ravel()).reshape(h.shape)
    return np.stack([_unit(h1), _unit(pcg_u32(h1.ravel()).reshape(h.shape))], axis=-1)


def pixel_sample_offsets(pattern: np.ndarray, seed: int, pixel_index, sigma_px: float,
                         mode: str = "shift") -> np.ndarray:
    """Gaussian sample offsets in pixels for each pixel index, shape (m, n, 2) float32.

    These are the samples ``clbl_render_ss`` draws in ``mode`` from the same pattern and seed
    (up to float32 libm)."""
    if mode not in MODES:
        raise ValueError(f"unknown sampling mode {mode!r}; known: {', '.join(MODES)}")
    pixel_index = np.atleast_1d(pixel_index)
    if mode == "shift":
        u = shifted_pattern(pattern, seed, pixel_index)
        return gauss_offset(u[..., 0], u[..., 1], sigma_px)
    if mode == "random":
        u = random_uniforms(seed, pixel_index, len(pattern))
        return gauss_offset(u[..., 0], u[..., 1], sigma_px)
    base = host_offsets(pattern, sigma_px).astype(np.float64)
    if mode == "fixed":
        return np.broadcast_to(base, (len(pixel_index), *base.shape)).astype(np.float32)
    c, s = pixel_rotations(seed, pixel_index)
    c, s = c[:, None], s[:, None]
    dx, dy = base[None, :, 0], base[None, :, 1]
    return np.stack([c * dx - s * dy, s * dx + c * dy], axis=-1).astype(np.float32)
