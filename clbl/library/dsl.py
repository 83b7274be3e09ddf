"""The notation device-library functions are written in: Python that builds IR.

A :class:`X` wraps one IR expression and overloads Python's arithmetic and comparisons, so a
formula reads as it does in C (``2.0 * ramp(x, s, 1) - x``), while Python itself plays the role
of C's preprocessor and constant folder: helper functions are inlined, loops over constants
(Gauss–Legendre nodes, series terms, ramp orders) unroll, and integer exponents specialize.
Every node is interned, so a subexpression written twice is one node and the lowering computes
it once.

Only scalars occur (float and bool): the band-limited primitives are scalar functions, and the
targets that need vectors (OpenCL lanes) make them of the scalar code.
"""

from __future__ import annotations

from clbl.ir import nodes as N

_INTERNED: dict[N.Expr, N.Expr] = {}


def _intern(node: N.Expr) -> N.Expr:
    return _INTERNED.setdefault(node, node)


def lift(value) -> "X":
    """A Python number or bool as a constant, an :class:`X` as itself."""
    if isinstance(value, X):
        return value
    if isinstance(value, bool):
        return X(N.TRUE if value else N.FALSE)
    if isinstance(value, (int, float)):
        return X(_intern(N.Const(float(value), "float")))
    raise TypeError(f"not an IR value: {value!r}")


def _op(op: str, ty: str, *args) -> "X":
    return X(_intern(N.Op(op, tuple(lift(a).e for a in args), ty)))


class X:
    """One IR expression in the library notation (float unless a comparison made it bool)."""

    __slots__ = ("e",)

    def __init__(self, e: N.Expr):
        self.e = e

    @property
    def ty(self) -> str:
        return self.e.ty

    def __add__(self, o): return _op("add", "float", self, o)
    def __radd__(self, o): return _op("add", "float", o, self)
    def __sub__(self, o): return _op("sub", "float", self, o)
    def __rsub__(self, o): return _op("sub", "float", o, self)
    def __mul__(self, o): return _op("mul", "float", self, o)
    def __rmul__(self, o): return _op("mul", "float", o, self)
    def __truediv__(self, o): return _op("div", "float", self, o)
    def __rtruediv__(self, o): return _op("div", "float", o, self)
    def __neg__(self): return _op("neg", "float", self)
    def __lt__(self, o): return _op("lt", "bool", self, o)
    def __le__(self, o): return _op("le", "bool", self, o)
    def __gt__(self, o): return _op("gt", "bool", self, o)
    def __ge__(self, o): return _op("ge", "bool", self, o)
    def __and__(self, o): return _op("and", "bool", self, o)
    def __or__(self, o): return _op("or", "bool", self, o)
    def __invert__(self): return _op("not", "bool", self)
    __hash__ = None  # == is not overloaded: an X is no dict key


def param(name: str, ty: str = "float") -> X:
    """A parameter of the function being written."""
    return X(_intern(N.Input(name, ty)))


def sel(cond, then, otherwise) -> X:
    """``cond ? then : otherwise`` (both sides are evaluated: no side effects exist)."""
    then, otherwise = lift(then), lift(otherwise)
    return X(_intern(N.Select(lift(cond).e, then.e, otherwise.e, then.ty)))


def builtin(fn: str, *args) -> X:
    """A builtin of the shading language (clbl.builtins) with GLSL's semantics."""
    return X(_intern(N.Call(fn, tuple(lift(a).e for a in args), "float")))


def call(fn: str, *args) -> X:
    """A call of another library function or intrinsic (clbl.library.registry)."""
    return X(_intern(N.LibCall(fn, tuple(lift(a).e for a in args), "float")))


# the builtins the library uses, as functions
def floor(x): return builtin("floor", x)
def exp(x): return builtin("exp", x)
def sin(x): return builtin("sin", x)
def cos(x): return builtin("cos", x)
def sqrt(x): return builtin("sqrt", x)
def fabs(x): return builtin("abs", x)
def sign(x): return builtin("sign", x)
def fmin(x, y): return builtin("min", x, y)
def fmax(x, y): return builtin("max", x, y)
def clamp(x, lo, hi): return builtin("clamp", x, lo, hi)


def ipow(x, n: int) -> X:
    """x^n for a constant n >= 0, as n - 1 multiplications (x * x * ... in order)."""
    x = lift(x)
    if n == 0:
        return lift(1.0)
    p = x
    for _ in range(n - 1):
        p = p * x
    return p


def horner(x, coeffs) -> X:
    """c0 x^k + ... + ck by Horner's rule, highest coefficient first."""
    acc = lift(coeffs[0])
    for c in coeffs[1:]:
        acc = acc * x + c
    return acc
