"""The band-limiting vocabulary, declared once, below every layer that uses it: the kernels,
the blurred functions, and the constants the float64 references (clbl.bandlimit.primitives) and
the device library (clbl.library.primitives) share.  docs/primitives.md derives them."""

from __future__ import annotations

import math

import numpy as np

#: the pixel-filter kernels, variance-matched to the width w: Gaussian σ = w, box half-width
#: √3·w, tent half-width √6·w
KERNELS = ("gauss", "box", "tent")
#: the kernel every command and config uses unless told otherwise: as accurate as the Gaussian
#: on the suite and cheaper (bench/bandlimit.py)
DEFAULT_KERNEL = "tent"
#: the band-limited scalar functions (fn of the primitive ``<fn>_<kernel>``)
FNS = ("abs", "sign", "step0", "sat", "fract", "sin", "cos", "exp", "pown", "smooth")
#: the band-limited noise functions (vec2 arguments, clbl.bandlimit.noise)
NOISE_FNS = ("pnoise", "gabor")
#: w at or below this (float32's 1e-7) gives f(x) exactly, on the device as in numpy
TINY_W = float(np.float32(1e-7))
SQRT3, SQRT6 = math.sqrt(3.0), math.sqrt(6.0)
#: Gaussian fract: the near (tail) form below this w, the Fourier series of FRACT_TERMS above
FRACT_SWITCH_W = 0.25
FRACT_TERMS = 3
#: nodes of the Gauss–Legendre rule on [0, 1] for the wide Gaussian sat and smooth
GL_NODES = 5


def gauss_legendre01(n: int = GL_NODES) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss–Legendre rule on [0, 1]."""
    t, c = np.polynomial.legendre.leggauss(n)
    return 0.5 * (t + 1.0), 0.5 * c
