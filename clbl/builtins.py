"""Every builtin of the shader language, declared once.

A :class:`Builtin` gives the name, the accepted signatures, the numpy
reference (float32, elementwise with broadcasting; the geometric functions
and the ``vector_args`` noise functions take arrays whose last axis is the vector
component), its derivative, its spelling in each target language, and whether
the builtin is a *candidate* for band-limiting.  The parser and type checker,
the interpreters (:mod:`clbl.lang.interp`, :mod:`clbl.ir.evaluate`), the
forward-mode derivative (:mod:`clbl.bandlimit.derivatives`) and the OpenCL,
GLSL, HLSL and WGSL printers (:mod:`clbl.codegen`) all read :data:`BUILTINS`:
adding a builtin that has no band-limited rule is one entry here (and its tests).

Signature letters: ``G`` genType (float, vec2..4), ``F`` float, ``g`` genType
or float (a float is broadcast), ``V`` vec3, ``P`` vec2 (a point), ``I`` int is also accepted where
the entry says so (abs, sign, min, max, clamp on int scalars).

Derivatives (``d``) are formulas of the arguments ``a, b, c`` and their derivatives
``da, db, dc`` in one direction, in Python's expression syntax (``x if cond else y`` for a
select, comparisons of the first components); ``"numeric"`` is a central finite difference
(the noises, whose hash lookups a formula would mirror at great cost); a ``{arity: formula}``
dict where the arities differ.

``curvature`` says over how much of its argument a builtin's Taylor expansion holds, for the
curvature width model (``"unit"``, ``"relative"`` or none).

Spellings: a target's function name, the builtin's own name unless given; HLSL and WGSL
default to GLSL's; a ``{arity: name}`` dict where the arities differ (``atan2``); the
geometric builtins are expanded by the lowering and have none.  Where a target has no such
function, ``helpers`` defines the one its spelling names (on scalars: the lowering
scalarizes), emitted at the top of every program for that target (:func:`helper_source`);
OpenCL's are in ``clbl/kernels/prelude.cl``, on lanes.
"""

from __future__ import annotations

import math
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


TARGETS = ("opencl", "glsl", "hlsl", "wgsl")

Spelling = str | dict[int, str] | None


@dataclass(frozen=True)
class Builtin:
    """One builtin function: signatures as (parameter letters, result letter)."""

    name: str
    signatures: tuple[tuple[str, str], ...]
    numpy: Callable
    d: str | dict[int, str]  # its derivative, or one per arity (module docstring)
    candidate: bool = False  # has a band-limited rule (non-linear, data-dependent)
    ints: bool = False  # also defined on int scalars, returning int
    geometric: bool = False  # reduces over vector components (length, dot, ...)
    vector_args: bool = False  # one scalar call on all components (noise), not componentwise
    # drawn on the unit cells of its first argument's components (gradient noise: a lattice
    # whose cells clbl.bandlimit.lattice fades and integrates, as it does a shader's own floor)
    lattice: bool = False
    becomes_candidate: bool = False  # canonical forms may make it one (pow(x, 2) is a square)
    # how far its argument may move before its second-order expansion stops holding (the
    # curvature width model's trust, clbl.bandlimit.widths.Curvature): "unit" (a unit of the
    # argument: a sine's radian, a fract's period), "relative" (the argument's own size: log,
    # sqrt, length), "" where the expansion does not break down (polynomial, piecewise linear
    # or piecewise constant)
    curvature: str = ""
    doc: str = ""
    spellings: tuple[tuple[str, Spelling], ...] = ()  # (target, spelling) where not the name
    helpers: tuple[tuple[str, str], ...] = ()  # (target, the definition its spelling names)

    def spelling(self, target: str, arity: int | None = None) -> str | None:
        """The function name in ``target`` (None: the lowering expands the builtin)."""
        if self.geometric:
            return None
        given = dict(self.spellings)
        for t in (target, "glsl") if target in ("hlsl", "wgsl") else (target,):
            if t in given:
                name = given[t]
                if isinstance(name, dict):
                    return name[arity if arity in name else min(name)]
                return name
        return self.name

    @property
    def arities(self) -> set[int]:
        return {len(params) for params, _ in self.signatures}


def _b(name, sigs, ref, d, **kw) -> Builtin:
    sigs = tuple(tuple(s.split("->")) for s in sigs.split())
    spellings = tuple((t, kw.pop(t)) for t in TARGETS if t in kw)
    helpers = tuple(kw.pop("helpers", {}).items())
    return Builtin(name, sigs, ref, d, spellings=spellings, helpers=helpers, **kw)


_ATAN2 = {1: "atan", 2: "atan2"}
_LN2, _LOG2E = "0.6931471805599453", "1.4426950408889634"
_MIN_MAX = "db if {} else da"

_DECLS = [
    _b("abs", "G->G", np.abs, "sign(a) * da", candidate=True, ints=True, opencl="clbl_abs"),
    _b("sign", "G->G", np.sign, "0", candidate=True, ints=True, opencl="clbl_sign"),
    _b("floor", "G->G", np.floor, "0", candidate=True),
    _b("ceil", "G->G", np.ceil, "0", candidate=True),
    _b("trunc", "G->G", np.trunc, "0", candidate=True),
    # to the nearest integer, halfway cases to the even one: GLSL leaves round()'s halfway
    # cases to the implementation (Mesa rounds them to even), roundEven, HLSL's round,
    # WGSL's round and OpenCL's rint round them to even
    _b("round", "G->G", np.rint, "0", candidate=True, opencl="rint", glsl="roundEven",
       hlsl="round", wgsl="round"),
    _b("fract", "G->G", _fract, "da", candidate=True, opencl="clbl_fract", hlsl="frac",
       curvature="unit"),
    _b("mod", "GG->G GF->G", _mod, "da - floor(a / b) * db", candidate=True,
       opencl="clbl_mod", hlsl="clbl_mod", wgsl="clbl_mod",  # (their fmod and % truncate)
       helpers={"hlsl": "float clbl_mod(float x, float y) { return x - y * floor(x / y); }",
                "wgsl": "fn clbl_mod(x: f32, y: f32) -> f32 { return x - y * floor(x / y); }"},
       curvature="unit"),
    _b("min", "GG->G GF->G", _min, _MIN_MAX.format("b < a"), candidate=True, ints=True,
       opencl="clbl_min"),
    _b("max", "GG->G GF->G", _max, _MIN_MAX.format("a < b"), candidate=True, ints=True,
       opencl="clbl_max"),
    _b("clamp", "GGG->G GFF->G", _clamp, "dc if a > c else (db if a < b else da)",
       candidate=True, ints=True, opencl="clbl_clamp"),
    _b("saturate", "G->G", lambda x: _clamp(x, f32(0), f32(1)), "da if a >= 0 and a <= 1 else 0",
       candidate=True, opencl="clbl_saturate", glsl="clbl_saturate", hlsl="saturate",
       wgsl="saturate",
       helpers={"glsl": "float clbl_saturate(float x) { return clamp(x, 0.0, 1.0); }"}),
    _b("mix", "GGG->G GGF->G", _mix, "da * (1 - c) + db * c + (b - a) * dc",
       opencl="clbl_mix", hlsl="lerp"),  # linear in its ends: no rule
    _b("step", "GG->G FG->G", _step, "0", candidate=True, opencl="clbl_step"),
    _b("smoothstep", "GGG->G FFG->G", _smoothstep,
       "6 * (clamp((c - a) / (b - a), 0, 1) * (1 - clamp((c - a) / (b - a), 0, 1)))"
       " * ((dc - da) / (b - a) - (c - a) * (db - da) / ((b - a) * (b - a)))",
       candidate=True, opencl="clbl_smoothstep", curvature="unit"),
    _b("sin", "G->G", np.sin, "cos(a) * da", candidate=True, curvature="unit"),
    _b("cos", "G->G", np.cos, "-sin(a) * da", candidate=True, curvature="unit"),
    _b("tan", "G->G", np.tan, "1 / (cos(a) * cos(a)) * da", curvature="unit"),
    _b("asin", "G->G", np.arcsin, "inversesqrt(1 - a * a) * da", curvature="unit"),
    _b("acos", "G->G", np.arccos, "-inversesqrt(1 - a * a) * da", curvature="unit"),
    _b("atan", "G->G GG->G", _atan, {1: "da / (1 + a * a)",
                                     2: "(b * da - a * db) / (b * b + a * a)"},
       opencl=_ATAN2, hlsl=_ATAN2, wgsl=_ATAN2, curvature="unit"),
    _b("sinh", "G->G", np.sinh, "cosh(a) * da", curvature="unit"),
    _b("cosh", "G->G", np.cosh, "sinh(a) * da", curvature="unit"),
    _b("tanh", "G->G", np.tanh, "(1 - tanh(a) * tanh(a)) * da", curvature="unit"),
    _b("asinh", "G->G", np.arcsinh, "inversesqrt(a * a + 1) * da", hlsl="clbl_asinh",
       helpers={"hlsl": "float clbl_asinh(float x) "
                        "{ return sign(x) * log(abs(x) + sqrt(x * x + 1.0)); }"},
       curvature="unit"),
    _b("acosh", "G->G", np.arccosh, "inversesqrt(a * a - 1) * da", hlsl="clbl_acosh",
       helpers={"hlsl": "float clbl_acosh(float x) { return log(x + sqrt(x * x - 1.0)); }"},
       curvature="unit"),
    _b("atanh", "G->G", np.arctanh, "1 / (1 - a * a) * da", hlsl="clbl_atanh",
       helpers={"hlsl": "float clbl_atanh(float x) { return 0.5 * log((1.0 + x) / (1.0 - x)); }"},
       curvature="unit"),
    _b("exp", "G->G", np.exp, "exp(a) * da", candidate=True, curvature="unit"),
    _b("exp2", "G->G", np.exp2, f"{_LN2} * exp2(a) * da", curvature="unit"),
    _b("log", "G->G", np.log, "1 / a * da", curvature="relative"),
    _b("log2", "G->G", np.log2, f"{_LOG2E} / a * da", curvature="relative"),
    _b("pow", "GG->G", np.power, "b * pow(a, b - 1) * da + log(a) * pow(a, b) * db",
       becomes_candidate=True, curvature="relative"),
    _b("sqrt", "G->G", np.sqrt, "0.5 / sqrt(a) * da", curvature="relative"),
    _b("inversesqrt", "G->G", lambda x: f32(1) / np.sqrt(x), "-0.5 * pow(a, -1.5) * da",
       opencl="clbl_inversesqrt", hlsl="rsqrt", wgsl="inverseSqrt", curvature="relative"),
    _b("radians", "G->G", lambda x: x * f32(np.pi / 180), f"{math.pi / 180!r} * da",
       opencl="clbl_radians"),
    _b("degrees", "G->G", lambda x: x * f32(180 / np.pi), f"{180 / math.pi!r} * da",
       opencl="clbl_degrees"),
    _b("length", "G->F", _length, "dot(a, da) / length(a)", geometric=True, curvature="relative"),
    _b("distance", "GG->F", lambda a, b: _length(a - b),
       "dot(a - b, da - db) / length(a - b)", geometric=True, curvature="relative"),
    _b("dot", "GG->F", _dot, "dot(da, b) + dot(a, db)", geometric=True),
    _b("normalize", "G->G", _normalize,
       "(da - normalize(a) * dot(normalize(a), da)) / length(a)", geometric=True,
       curvature="relative"),
    _b("cross", "VV->V", _cross, "cross(da, b) + cross(a, db)", geometric=True),
    _b("pnoise", "P->F", noise.pnoise, "numeric", candidate=True, vector_args=True,
       lattice=True, opencl="clbl_pnoise", glsl="clbl_pnoise",
       doc="improved Perlin noise (2002) in 2-D, about [-1, 1], mean 0"),
    _b("gabor", "PFF->F", noise.gabor, "numeric", candidate=True, vector_args=True,
       opencl="clbl_gabor", glsl="clbl_gabor",
       doc="Gabor noise gabor(p, frequency, orientation), unit variance"),
]

BUILTINS: dict[str, Builtin] = {b.name: b for b in _DECLS}

# HLSL spellings accepted as aliases of GLSL builtins (saturate is a builtin of its own), and
# GLSL's roundEven, which is clbl's round.
ALIASES = {"frac": "fract", "lerp": "mix", "rsqrt": "inversesqrt", "atan2": "atan",
           "roundEven": "round"}


def _cofactors(m):
    """The cofactor matrix of (..., n, n) arrays, by determinants of minors (finite for a
    singular matrix, unlike numpy's inverse, which raises)."""
    n = m.shape[-1]
    out = np.empty_like(m)
    for i in range(n):
        for j in range(n):
            minor = np.delete(np.delete(m, i, axis=-2), j, axis=-1)
            det = np.linalg.det(minor) if n > 1 else np.ones(m.shape[:-2], m.dtype)
            out[..., i, j] = (-1) ** (i + j) * det
    return out


def _inverse(m):
    det = np.linalg.det(m).astype(f32)
    return (np.swapaxes(_cofactors(m), -1, -2) / det[..., None, None]).astype(f32)


def _pixel_dot(a, b):
    """dot() of per-pixel values: (n,) scalars or (n, K) vectors."""
    return a * b if a.ndim == 1 else np.sum(a * b, axis=-1)


def _along(s, like):
    """A per-pixel scalar shaped to scale ``like``'s values."""
    return s if like.ndim == 1 else s[:, None]


def _reflect(i, n):
    return (i - _along(f32(2) * _pixel_dot(n, i), n) * n).astype(f32)


def _refract(i, n, eta):
    d = _pixel_dot(n, i)
    k = f32(1) - eta * eta * (f32(1) - d * d)
    out = _along(eta, i) * i - _along(eta * d + np.sqrt(np.maximum(k, 0)), n) * n
    return np.where(_along(k < 0, i), f32(0), out).astype(f32)


def _faceforward(n, i, nref):
    return np.where(_along(_pixel_dot(nref, i) < 0, n), n, -n).astype(f32)


@dataclass(frozen=True)
class ExpandedFunction:
    """A builtin that elaboration writes out in other operations (clbl.ir.expand), so it
    never reaches the IR: it needs no derivative, rule or spelling of its own.
    ``params``/``result`` letters: ``G`` float or a float vector (every G the same type),
    ``F`` float, ``M`` a square matrix (every M the same), ``V`` a float vector (of the
    matrix's size), ``N`` a vector of numbers (float, int or uint), ``A`` any vector (bool
    ones too), ``B`` a bool vector (of the first argument's size), ``b`` bool.
    ``compares``: the IR comparison a componentwise comparison is made of (a band-limiting
    candidate, as ``a < b`` is).
    ``numpy`` takes per-pixel values: scalars (n,), vectors (n, K), matrices as (n, C, R)
    arrays, column c of the matrix at ``[:, c]`` (GLSL's ``m[c]``)."""

    name: str
    params: str
    result: str
    numpy: Callable
    compares: str | None = None


EXPANDED: dict[str, ExpandedFunction] = {f.name: f for f in (
    ExpandedFunction("reflect", "GG", "G", _reflect),
    ExpandedFunction("refract", "GGF", "G", _refract),
    ExpandedFunction("faceforward", "GGG", "G", _faceforward),
    # componentwise comparisons give a bool vector (``B``; ``b`` a bool); ``site`` (below)
    ExpandedFunction("lessThan", "NN", "B", np.less, compares="lt"),
    ExpandedFunction("lessThanEqual", "NN", "B", np.less_equal, compares="le"),
    ExpandedFunction("greaterThan", "NN", "B", np.greater, compares="gt"),
    ExpandedFunction("greaterThanEqual", "NN", "B", np.greater_equal, compares="ge"),
    ExpandedFunction("equal", "AA", "B", np.equal, compares="eq"),
    ExpandedFunction("notEqual", "AA", "B", np.not_equal, compares="ne"),
    ExpandedFunction("all", "B", "b", lambda b: np.all(b, axis=-1)),
    ExpandedFunction("any", "B", "b", lambda b: np.any(b, axis=-1)),
    ExpandedFunction("not", "B", "B", np.logical_not),
    # NaN is the one value unequal to itself; an infinity is past the largest float
    ExpandedFunction("isnan", "G", "B", np.isnan),
    ExpandedFunction("isinf", "G", "B", np.isinf),
    # the 32 bits of a float read as an int or a uint, and back (``i``/``u`` int or uint
    # scalars or vectors; results ``I``, ``U``, ``f`` of the first argument's size)
    ExpandedFunction("floatBitsToInt", "G", "I", lambda x: x.view(np.int32)),
    ExpandedFunction("floatBitsToUint", "G", "U", lambda x: x.view(np.uint32)),
    ExpandedFunction("intBitsToFloat", "i", "f", lambda x: x.view(np.float32)),
    ExpandedFunction("uintBitsToFloat", "u", "f", lambda x: x.view(np.float32)),
    ExpandedFunction("transpose", "M", "M", lambda m: np.swapaxes(m, -1, -2)),
    ExpandedFunction("determinant", "M", "F", lambda m: np.linalg.det(m).astype(f32)),
    # stored transposed, A = Mᵀ, so inverse(M) is stored as (M⁻¹)ᵀ = A⁻¹
    ExpandedFunction("inverse", "M", "M", _inverse),
    ExpandedFunction("matrixCompMult", "MM", "M", lambda a, b: a * b),
    # c·rᵀ: column j is c·r[j]
    ExpandedFunction("outerProduct", "VV", "M", lambda c, r: r[..., :, None] * c[..., None, :]),
)}


def helper_source(target: str) -> str:
    """The definitions of every builtin helper ``target`` needs (Builtin.helpers), one a line."""
    return "".join(text + "\n" for b in BUILTINS.values() for t, text in b.helpers
                   if t == target)


def spell(fn: str, target: str, arity: int) -> str:
    """A call's function name in ``target``: a builtin's spelling (clbl's own helpers, the
    band-limited primitives, are spelled as they are named)."""
    b = BUILTINS.get(fn)
    return fn if b is None else b.spelling(target, arity) or fn


def lookup(name: str) -> Builtin | None:
    """The builtin called ``name`` (aliases resolved), or None."""
    return BUILTINS.get(ALIASES.get(name, name))
