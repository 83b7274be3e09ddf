"""Printing functions: the device library (clbl.library) and the generated shader function, for
any target, through the one lowering (clbl.codegen.lower) and C-family printer.

A target supplies its spelling: ``name`` (the key of intrinsic spellings), ``scalar_type``,
``literal``, ``select``, ``convert``, ``call``, ``arg`` (a call argument as the target needs it:
OpenCL casts scalar literals to lanes), ``type_name`` (an IR type in a signature),
``construct`` (a vector from components) and ``function_text`` (a definition from its
signature, temporaries and result).
"""

from __future__ import annotations

from clbl.codegen.ctree import CName
from clbl.codegen.lower import lower
from clbl.ir import nodes as N
from clbl.ir.loops import walk_all
from clbl.lang import types as T
from clbl.library import FUNCTIONS, closure
from clbl.library.registry import TABLES, tables_of
from clbl.library.primitives import function_name, vector_args


class _Params:
    """The target, but inputs are the function's own parameters (whole vectors by name)."""

    def __init__(self, target):
        self._target = target

    def __getattr__(self, attr):
        return getattr(self._target, attr)

    def input(self, name: str, ty: str):
        if T.size(ty) == 1:
            return [CName(name)]
        return [CName(f"{name}.{'xyzw'[i]}") for i in range(T.size(ty))]

    def uniform(self, e: N.Uniform):
        return self.input(e.name, e.ty)


def function_source(name: str, params: list[tuple[str, str]], body: N.Expr, target,
                    doc: str = "") -> str:
    """``name(params) -> body.ty`` on ``target``; ``params`` are (name, IR type) pairs."""
    code = lower(body, _Params(target))
    outs = code.outputs
    if not T.is_float(body.ty):
        outs = [target.convert(x, body.ty, "float") for x in outs]
    ret_ty = "float" if len(outs) == 1 else f"vec{len(outs)}"
    result = outs[0] if len(outs) == 1 else target.construct(ret_ty, outs)
    text = target.function_text(name, params, ret_ty, code.decls, result)
    return (f"/* {doc} */\n" if doc else "") + text


_SPELLED = {"Φ": "Phi", "φ": "phi", "√": "sqrt", "−": "-", "≤": "<=", "≥": ">=", "σ": "sigma",
            "π": "pi", "·": "*", "×": "x", "∫": "int", "Σ": "sum", "μ": "mu", "ω": "omega"}


def ascii_comment(text: str) -> str:
    """``text`` in ASCII for a comment (GLSL and WGSL comments allow no more): x² → x2, R₁ → R1,
    Greek letters and operators spelled out."""
    import unicodedata

    text = "".join(_SPELLED.get(c, c) for c in text)
    text = unicodedata.normalize("NFKD", text)
    return text.encode("ascii", "ignore").decode().replace("*/", "* /")


def library_source(names, target) -> str:
    """The library functions ``names`` (and everything they call) on ``target``, callees first,
    after the constant tables they read."""
    order = closure(names, target.name)
    parts = [target.table_text(TABLES[t]) for t in tables_of(order)]
    for name in order:
        f = FUNCTIONS[name]
        doc = ascii_comment(f.doc.splitlines()[0]) if f.doc else ""
        parts.append(function_source(name, [(p, "float") for p in f.params], f.body, target, doc))
    return "\n".join(parts)


def primitive_functions(root: N.Expr) -> list[str]:
    """The library functions of the band-limited primitives ``root`` calls (noise excepted:
    clbl.bandlimit.noise), in a stable order."""
    names = set()
    for e in walk_all(root):  # (a kept loop's body too)
        if isinstance(e, N.BLCall) and not vector_args(e.prim):
            names.add(function_name(e.prim, *(int(a.value) for a in e.args[2:]
                                              if isinstance(a, N.Const))))
    return sorted(names)


def noise_functions(root: N.Expr) -> list[str]:
    """The library functions of the noise ``root`` calls, plain (pnoise, gabor) or band-limited
    (the shading languages' noise; OpenCL has its own lane code, kernels/noise.cl)."""
    from clbl.builtins import BUILTINS

    names = set()
    for e in walk_all(root):  # (a kept loop's body too)
        if isinstance(e, N.Call) and BUILTINS[e.fn].vector_args:
            names.add(f"clbl_{e.fn}")
        elif isinstance(e, N.BLCall) and vector_args(e.prim):
            names.add(function_name(e.prim))
    return sorted(names)
