"""The band-limiting vocabulary, declared once, below every layer that uses it: the kernels,
the blurred functions, and the constants the float64 references (clbl.bandlimit.primitives) and
the device library (clbl.library.primitives) share.  docs/primitives.md derives them."""

from __future__ import annotations

import math
from enum import StrEnum

import numpy as np


class Filter(StrEnum):
    """The pixel filter a band-limited shader is convolved with (called the *kernel* in the CLI,
    the YAML and metrics.json), variance-matched to the width w: Gaussian σ = w, box half-width
    √3·w, tent half-width √6·w.  A str whose value is its name there and in the primitives'
    names (``step0_tent``); :meth:`parse` reads a name at the edge, with the one message."""

    GAUSS = "gauss"
    BOX = "box"
    TENT = "tent"

    @classmethod
    def parse(cls, name: str) -> "Filter":
        try:
            return cls(name)
        except ValueError:
            raise ValueError(f"unknown kernel {name!r}; known: "
                             f"{', '.join(f.value for f in cls)}") from None

    @property
    def half_width(self) -> float:
        """The support's half-width per unit w (unbounded for the Gaussian)."""
        return {"gauss": math.inf, "box": math.sqrt(3.0), "tent": math.sqrt(6.0)}[self.value]

    @property
    def moments(self) -> tuple[float, float]:
        """(m4/σ⁴, m6/σ⁶) of the unit-variance filter (m2 = σ² = 1)."""
        return {"gauss": (3.0, 15.0), "box": (9.0 / 5.0, 27.0 / 7.0),
                "tent": (12.0 / 5.0, 54.0 / 7.0)}[self.value]


#: the pixel filters' names (Filter's values)
KERNELS = tuple(f.value for f in Filter)
#: the kernel every command and config uses unless told otherwise: as accurate as the Gaussian
#: on the suite and cheaper (bench/bandlimit.py)
DEFAULT_KERNEL = Filter.TENT
#: the band-limited scalar functions (fn of the primitive ``<fn>_<kernel>``)
FNS = ("abs", "sign", "step0", "sat", "fract", "sin", "cos", "exp", "pown", "smooth")
#: the band-limited noise functions (vec2 arguments, clbl.bandlimit.noise)
NOISE_FNS = ("pnoise", "gabor")


def primitive_name(fn: str, kernel: str) -> str:
    """The band-limited primitive of ``fn`` under the pixel filter ``kernel``, ``step0_tent``:
    its name in the IR (N.BLCall.prim), in the library (``clbl_bl_step0_tent``) and in the cost
    table (``bl/step0_tent``); :func:`primitive_parts` reads one back."""
    return f"{fn}_{Filter.parse(kernel).value}"


def primitive_parts(name: str) -> tuple[str, Filter | None]:
    """(fn, filter) of a primitive's name; (name, None) for a name without a filter."""
    fn, _, kernel = name.rpartition("_")
    return (fn, Filter(kernel)) if fn and kernel in KERNELS else (name, None)
#: w at or below this (float32's 1e-7) gives f(x) exactly, on the device as in numpy
TINY_W = float(np.float32(1e-7))
#: the largest float32: a value above it is no number (band-limited nodes keep the original's)
FLT_MAX = float(np.finfo(np.float32).max)
SQRT3, SQRT6 = Filter.BOX.half_width, Filter.TENT.half_width
#: Gaussian fract: the near (tail) form below this w, the Fourier series of FRACT_TERMS above
FRACT_SWITCH_W = 0.25
FRACT_TERMS = 3
#: nodes of the Gauss–Legendre rule on [0, 1] for the wide Gaussian sat and smooth
GL_NODES = 5

# ---- noise (clbl/noise.py, clbl/bandlimit/noise.py) ---------------------------------------
#: Gabor: the band-limited sum reaches this many cells per axis; the widest envelope variance
#: it sums exactly
GABOR_MAX_CELLS = 2
GABOR_VAR_CAP = (GABOR_MAX_CELLS / 4.0) ** 2
#: Perlin: the largest σ per axis of the exact 4×4-corner sum (box, tent: half-width 1 cell)
PNOISE_CAP = {"box": 1.0 / SQRT3, "tent": 1.0 / SQRT6, "gauss": 0.3}
#: beyond the cap: a(σ) = 1 / (1 + κ (σ − cap)) per axis
PNOISE_KAPPA = 2.1
#: the ψ̂ branch split at u = −½ (the near and far forms)
PNOISE_SPLIT = -0.5
#: m4/σ⁴ and m6/σ⁶ of the variance-matched kernels (m2 = σ²)
PNOISE_MOMENTS = {f.value: f.moments for f in Filter}


def gauss_legendre01(n: int = GL_NODES) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss–Legendre rule on [0, 1]."""
    t, c = np.polynomial.legendre.leggauss(n)
    return 0.5 * (t + 1.0), 0.5 * c
