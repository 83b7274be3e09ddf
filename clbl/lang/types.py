"""The value types of the shader language and their shapes."""

from __future__ import annotations

import math

FLOAT_TYPES = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}
SCALARS = ("float", "int", "uint", "bool")
ALL_TYPES = ("float", "int", "uint", "bool", "vec2", "vec3", "vec4")
INTEGERS = ("int", "uint")
# Square float matrices, by their columns (column-major, as GLSL): a front-end type.  A
# matrix never reaches the IR: elaboration keeps it as its column vectors.
MATRIX_TYPES = {"mat2": 2, "mat3": 3, "mat4": 4}
# Vectors of bools (comparisons' componentwise results): a front-end type too, held as its
# bool components.
BOOL_VECTORS = {"bvec2": 2, "bvec3": 3, "bvec4": 4}
# Vectors of integers (hashes of lattice cells), held as their int or uint components.
INT_VECTORS = {f"{p}vec{n}": (kind, n) for p, kind in (("i", "int"), ("u", "uint"))
               for n in (2, 3, 4)}
# Other spellings of the types, by the languages shaders come in: GLSL's matNxN, HLSL's
# (Unity's, a Cg shader's) float2/half3/float2x2.
TYPE_SPELLINGS = {
    **{f"mat{n}x{n}": f"mat{n}" for n in (2, 3, 4)},
    **{f"{s}{n}": f"vec{n}" for s in ("float", "half") for n in (2, 3, 4)},
    **{f"{s}{n}x{n}": f"mat{n}" for s in ("float", "half") for n in (2, 3, 4)},
    **{f"bool{n}": f"bvec{n}" for n in (2, 3, 4)},
    **{f"{s}{n}": f"{p}vec{n}" for s, p in (("int", "i"), ("uint", "u")) for n in (2, 3, 4)},
    "half": "float",
}

SWIZZLE_SETS = ("xyzw", "rgba", "stpq")


def size(ty: str) -> int:
    """Number of components (1 for scalars, N·N for a matN)."""
    if ty in MATRIX_TYPES:
        return MATRIX_TYPES[ty] ** 2
    if ty in INT_VECTORS:
        return INT_VECTORS[ty][1]
    return FLOAT_TYPES.get(ty) or BOOL_VECTORS.get(ty, 1)


def is_float(ty: str) -> bool:
    """float or a float vector."""
    return ty in FLOAT_TYPES


def is_vector(ty: str) -> bool:
    return ty in FLOAT_TYPES and ty != "float"


def is_matrix(ty: str) -> bool:
    return ty in MATRIX_TYPES


def columns(ty: str) -> int:
    """A square matrix's size (mat3: 3 columns of vec3)."""
    return MATRIX_TYPES[ty]


def mat_of(n: int) -> str:
    return f"mat{n}"


def is_array(ty: str) -> bool:
    return ty.endswith("]") and not ty.endswith("[]")


def array_of(element: str, length: int) -> str:
    """The type ``element[length]`` (as GLSL writes it)."""
    return f"{element}[{length}]"


def element(ty: str) -> tuple[str, int]:
    """An array type's element type and length."""
    head, _, length = ty[:-1].rpartition("[")
    return head, int(length)


def is_bvec(ty: str) -> bool:
    return ty in BOOL_VECTORS


def bvec_of(n: int) -> str:
    return "bool" if n == 1 else f"bvec{n}"


def is_ivec(ty: str) -> bool:
    """An int or uint vector."""
    return ty in INT_VECTORS


def vector_of(kind: str, n: int) -> str:
    """The type of ``n`` components of ``kind`` (float, int, uint or bool); n = 1: the scalar."""
    if n == 1:
        return kind
    return {"float": "vec", "int": "ivec", "uint": "uvec", "bool": "bvec"}[kind] + str(n)


def is_vectorlike(ty: str) -> bool:
    """A vector of any kind: componentwise arithmetic, swizzles and indices apply."""
    return is_vector(ty) or is_bvec(ty) or is_ivec(ty)


def is_integer(ty: str) -> bool:
    """int, uint, or a vector of them."""
    return ty in INTEGERS or is_ivec(ty)


def is_struct(ty: str) -> bool:
    """A struct type: ``Name{field:type,...}``, its layout spelled out in the type itself (the
    type checker resolves a struct's name to it), so no pass needs a table of structs."""
    return ty.endswith("}")


def struct_of(name: str, fields) -> str:
    return name + "{" + ",".join(f"{n}:{t}" for n, t in fields) + "}"


def struct_name(ty: str) -> str:
    return ty[:ty.index("{")]


def fields(ty: str) -> list[tuple[str, str]]:
    """A struct type's (name, type) fields, in declaration order."""
    body, out, depth, start = ty[ty.index("{") + 1:-1], [], 0, 0
    for i, c in enumerate(body + ","):
        if c in "{[":
            depth += 1
        elif c in "}]":
            depth -= 1
        elif c == "," and depth == 0:
            name, _, t = body[start:i].partition(":")
            out.append((name, t))
            start = i + 1
    return out


def display(ty: str) -> str:
    """A type as the author wrote it (a struct by its name)."""
    if is_array(ty):
        part, n = element(ty)
        return f"{display(part)}[{n}]"
    return struct_name(ty) if is_struct(ty) else ty


def is_aggregate(ty: str) -> bool:
    """A value elaboration holds as parts (a matrix's columns, an array's elements, a bool
    vector's components)."""
    return is_matrix(ty) or is_array(ty) or is_bvec(ty) or is_ivec(ty) or is_struct(ty)


def parts(ty: str) -> tuple[str, int]:
    """The type and number of an aggregate's parts: mat3 → (vec3, 3), float[4] → (float, 4),
    bvec2 → (bool, 2)."""
    if is_matrix(ty):
        return vec_of(columns(ty)), columns(ty)
    if is_bvec(ty):
        return "bool", BOOL_VECTORS[ty]
    if is_ivec(ty):
        return INT_VECTORS[ty]
    return element(ty)


def shape(ty: str) -> tuple[int, ...]:
    """The per-pixel array shape of a value: () scalar, (K,) vector, (C, R) matrix (a column
    per row of the array), (L, ...) an array of L elements."""
    if is_aggregate(ty):
        part, n = parts(ty)
        return (n,) + shape(part)
    return (size(ty),) if is_vector(ty) else ()


def scalar_kind(ty: str) -> str:
    """The kind of number a value is made of: float, int or bool ("struct" for a struct)."""
    while is_aggregate(ty):
        if is_struct(ty):
            return "struct"
        ty = parts(ty)[0]
    return "float" if is_float(ty) else ty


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
