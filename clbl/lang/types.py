"""The value types of the shader language and their shapes."""

from __future__ import annotations

import math

FLOAT_TYPES = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}
SCALARS = ("float", "int", "bool")
ALL_TYPES = ("float", "int", "bool", "vec2", "vec3", "vec4")

SWIZZLE_SETS = ("xyzw", "rgba", "stpq")


def size(ty: str) -> int:
    """Number of components (1 for scalars)."""
    return FLOAT_TYPES.get(ty, 1)


def is_float(ty: str) -> bool:
    """float or a float vector."""
    return ty in FLOAT_TYPES


def is_vector(ty: str) -> bool:
    return ty in FLOAT_TYPES and ty != "float"


def vec_of(n: int) -> str:
    """The float type with ``n`` components."""
    return "float" if n == 1 else f"vec{n}"


def swizzle_indices(fields: str) -> tuple[int, ...] | None:
    """Component indices of a swizzle, or None if it mixes sets or is invalid."""
    for letters in SWIZZLE_SETS:
        if all(c in letters for c in fields):
            return tuple(letters.index(c) for c in fields)
    return None


def to_int32(value) -> int:
    """Device int semantics: wrap to 32 bits; non-finite floats (undefined in GLSL) give 0."""
    if isinstance(value, float) or hasattr(value, "dtype") and value.dtype.kind == "f":
        value = float(value)
        if not math.isfinite(value):
            return 0
        value = math.trunc(value)
    return (int(value) + 2**31) % 2**32 - 2**31


def is_sampler(ty: str) -> bool:
    """A texture sampler type (declared by shaders as found; any use is refused)."""
    return "sampler" in ty
