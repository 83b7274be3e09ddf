"""Every builtin of the shader language, declared once.

A :class:`Builtin` gives the name, the accepted signatures, the numpy
reference (float32, elementwise with broadcasting; the geometric functions
and the ``vector_args`` noise functions take arrays whose last axis is the vector
component) and whether the builtin
is a *candidate* for band-limiting.  The OpenCL name table
(:mod:`clbl.codegen.opencl`), and later the rule table and the GLSL table, are
keyed by :data:`BUILTINS`; tests assert the key sets agree.

Signature letters: ``G`` genType (float, vec2..4), ``F`` float, ``g`` genType
or float (a float is broadcast), ``V`` vec3, ``P`` vec2 (a point), ``I`` int is also accepted where
the entry says so (abs, sign, min, max, clamp on int scalars).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from clbl import noise

f32 = np.float32


def _where(c, a, b):
    return np.where(c, a, b).astype(np.result_type(a, b))


def _min(x, y):
    return _where(y < x, y, x)  # GLSL: y < x ? y : x


def _max(x, y):
    return _where(x < y, y, x)  # GLSL: x < y ? y : x


def _clamp(x, lo, hi):
    return _min(_max(x, lo), hi)


def _fract(x):
    return x - np.floor(x)


def _mod(x, y):
    return x - y * np.floor(x / y)


def _mix(x, y, a):
    return x * (f32(1) - a) + y * a


def _step(edge, x):
    return _where(x < edge, f32(0), f32(1)).astype(np.result_type(edge, x, f32))


def _smoothstep(e0, e1, x):
    t = _clamp((x - e0) / (e1 - e0), f32(0), f32(1))
    return t * t * (f32(3) - f32(2) * t)


def _dot(a, b):
    return np.sum(a * b, axis=-1, dtype=np.float32)


def _length(a):
    return np.sqrt(_dot(a, a))


def _normalize(a):
    return a / _length(a)[..., None]


def _cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - b[..., 1] * a[..., 2],
                     a[..., 2] * b[..., 0] - b[..., 2] * a[..., 0],
                     a[..., 0] * b[..., 1] - b[..., 0] * a[..., 1]], axis=-1)


def _atan(y, x=None):
    return np.arctan(y) if x is None else np.arctan2(y, x)


@dataclass(frozen=True)
class Builtin:
    """One builtin function: signatures as (parameter letters, result letter)."""

    name: str
    signatures: tuple[tuple[str, str], ...]
    numpy: Callable
    candidate: bool = False  # has a band-limited rule (non-linear, data-dependent)
    ints: bool = False  # also defined on int scalars, returning int
    geometric: bool = False  # reduces over vector components (length, dot, ...)
    vector_args: bool = False  # one scalar call on all components (noise), not componentwise
    becomes_candidate: bool = False  # canonical forms may make it one (pow(x, 2) is a square)
    doc: str = ""


def _b(name, sigs, ref, **kw) -> Builtin:
    sigs = tuple(tuple(s.split("->")) for s in sigs.split())
    return Builtin(name, sigs, ref, **kw)


_DECLS = [
    _b("abs", "G->G", np.abs, candidate=True, ints=True),
    _b("sign", "G->G", np.sign, candidate=True, ints=True),
    _b("floor", "G->G", np.floor, candidate=True),
    _b("ceil", "G->G", np.ceil, candidate=True),
    _b("trunc", "G->G", np.trunc, candidate=True),
    _b("fract", "G->G", _fract, candidate=True),
    _b("mod", "GG->G GF->G", _mod, candidate=True),
    _b("min", "GG->G GF->G", _min, candidate=True, ints=True),
    _b("max", "GG->G GF->G", _max, candidate=True, ints=True),
    _b("clamp", "GGG->G GFF->G", _clamp, candidate=True, ints=True),
    _b("saturate", "G->G", lambda x: _clamp(x, f32(0), f32(1)), candidate=True),
    _b("mix", "GGG->G GGF->G", _mix),  # linear in its ends: no rule
    _b("step", "GG->G FG->G", _step, candidate=True),
    _b("smoothstep", "GGG->G FFG->G", _smoothstep, candidate=True),
    _b("sin", "G->G", np.sin, candidate=True),
    _b("cos", "G->G", np.cos, candidate=True),
    _b("tan", "G->G", np.tan),
    _b("asin", "G->G", np.arcsin),
    _b("acos", "G->G", np.arccos),
    _b("atan", "G->G GG->G", _atan),
    _b("exp", "G->G", np.exp, candidate=True),
    _b("exp2", "G->G", np.exp2),
    _b("log", "G->G", np.log),
    _b("log2", "G->G", np.log2),
    _b("pow", "GG->G", np.power, becomes_candidate=True),
    _b("sqrt", "G->G", np.sqrt),
    _b("inversesqrt", "G->G", lambda x: f32(1) / np.sqrt(x)),
    _b("radians", "G->G", lambda x: x * f32(np.pi / 180)),
    _b("degrees", "G->G", lambda x: x * f32(180 / np.pi)),
    _b("length", "G->F", _length, geometric=True),
    _b("distance", "GG->F", lambda a, b: _length(a - b), geometric=True),
    _b("dot", "GG->F", _dot, geometric=True),
    _b("normalize", "G->G", _normalize, geometric=True),
    _b("cross", "VV->V", _cross, geometric=True),
    _b("pnoise", "P->F", noise.pnoise, candidate=True, vector_args=True,
       doc="improved Perlin noise (2002) in 2-D, about [-1, 1], mean 0"),
    _b("gabor", "PFF->F", noise.gabor, candidate=True, vector_args=True,
       doc="Gabor noise gabor(p, frequency, orientation), unit variance"),
]

BUILTINS: dict[str, Builtin] = {b.name: b for b in _DECLS}

# HLSL spellings accepted as aliases of GLSL builtins (saturate is a builtin of its own).
ALIASES = {"frac": "fract", "lerp": "mix", "rsqrt": "inversesqrt", "atan2": "atan"}


def lookup(name: str) -> Builtin | None:
    """The builtin called ``name`` (aliases resolved), or None."""
    return BUILTINS.get(ALIASES.get(name, name))
