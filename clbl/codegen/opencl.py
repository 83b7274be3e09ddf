"""The OpenCL C target: lane types, literals, the builtin name table, and the
assembly of a complete program (lane header, prelude, scene, generated
``clbl_shade``, render harness).

Every scalar of the shader is a whole SIMD lane group (``lanef`` =
``floatN``): PoCL vectorizes explicit vector code with math builtins but not
scalar code across work-items (DEVELOPERS.md), so the generated code computes
``CLBL_LANES`` pixels or samples per work-item.
"""

from __future__ import annotations

import hashlib
from importlib import resources

from clbl.builtins import spell
from clbl.codegen.ctree import (CCall, CCast, CExpr, CGuard, CLit, CLoop, CName, CStateLoop,
                                 float_literal_text, fmt, fmt_decl, int_text)
from clbl.codegen.functions import library_source, noise_functions, primitive_functions
from clbl.codegen.lower import lower
from clbl.ir import nodes as N
from clbl.ir.mapper import walk
from clbl.lang import types as T
from clbl.library.spec import KERNELS, primitive_name
from clbl.noise import opencl_table
from clbl.scene import header, inputs

CODEGEN_VERSION = 1
DEFAULT_LANES = 16
LANE_CHOICES = (1, 2, 4, 8, 16)

# Slot of each scene input in the ``in`` array the harness fills (render.cl)
INPUT_LAYOUT = inputs.SLOTS



def float_literal(value: float) -> str:
    """A float32 literal in OpenCL C."""
    return float_literal_text(value, "NAN", "INFINITY", "(-INFINITY)", suffix="f")


class OpenCLTarget:
    """Scalar (lane) target used by :mod:`clbl.codegen.lower`."""

    name = "opencl"

    def scalar_type(self, ty: str) -> str:
        return "lanef" if T.is_float(ty) else "laneu" if ty == "uint" else "lanei"

    def literal(self, value, ty: str) -> CExpr:
        if ty == "float":
            return CLit(float_literal(float(value)))
        if ty == "bool":
            return CLit("(lanei)(-1)" if value else "(lanei)(0)")
        if ty == "uint":
            return CLit(f"{int(value) % 2**32}u")
        return CLit(int_text(value))

    def input(self, name: str, ty: str) -> list[CExpr]:
        base = INPUT_LAYOUT[name]
        return [CName(f"in[{base + i}]") for i in range(T.size(ty))]

    def uniform(self, e: N.Uniform) -> list[CExpr]:
        # the render's values, compiled in: a uniform is the same for every pixel of a run
        scalar = "float" if T.is_float(e.ty) else e.ty
        return [self.literal(v, scalar) for v in e.value]

    def _lane(self, x: CExpr, ty: str) -> CExpr:
        # Literals are scalars in C; vector builtins and select need lane-typed operands.
        return CCast(self.scalar_type(ty), x) if isinstance(x, CLit) else x

    def select(self, cond, then, otherwise, ty: str) -> CExpr:
        return CCall("select", (self._lane(otherwise, ty), self._lane(then, ty), cond))

    def bitcast(self, x: CExpr, src: str, dst: str) -> CExpr:
        return CCall({"uint": "as_laneu", "int": "as_lanei", "float": "as_lanef"}[dst],
                     (self._lane(x, src),))

    def shift_amount(self, x: CExpr, ty: str, value_ty: str) -> CExpr:
        # a vector shift takes an amount of the value's own lane type
        return x if ty == value_ty or isinstance(x, CLit) else self.convert(x, ty, value_ty)

    def convert(self, x: CExpr, src: str, dst: str) -> CExpr:
        if src == "float" and dst == "uint":  # the bits of the int it truncates to
            return CCall("as_laneu", (CCall("convert_lanei", (self._lane(x, src),)),))
        if {src, dst} == {"int", "uint"}:  # the bits kept, as in C
            return CCall("as_laneu" if dst == "uint" else "as_lanei", (self._lane(x, src),))
        if src == "uint" and dst == "float":
            return CCall("convert_lanef_u", (self._lane(x, src),))
        if dst == "bool":  # of a lane value: a literal's comparison would be a scalar int
            return CCall("CLBL_NONZERO", (self._lane(x, src),))
        if src == "bool":
            one, zero = ("1.0f", "0.0f") if dst == "float" else ("1", "0")
            return self.select(x, CLit(one), CLit(zero), dst)
        return CCall("convert_lanef" if dst == "float" else "convert_lanei", (self._lane(x, src),))

    def param(self, index: int) -> CExpr:
        return CCast("lanef", CName(f"params[{index}]"))

    def arg(self, x: CExpr, ty: str) -> CExpr:
        return self._lane(x, ty)

    def type_name(self, ty: str) -> str:
        if T.size(ty) != 1:
            raise ValueError("OpenCL library functions take lanes of scalars, not vectors")
        return self.scalar_type(ty)

    def index(self, name: str, index: CExpr, ty: str) -> CExpr:
        # a table lookup per lane: its gather function (table_text)
        return CCall(f"{name}_at", (self._lane(index, "int"),))

    def table_text(self, t) -> str:
        elem = "float" if t.ty == "float" else "uint" if t.ty == "uint" else "int"
        values = ", ".join(fmt(self.literal(v, t.ty)) for v in t.values)
        lane = self.scalar_type(t.ty)
        return (f"__constant {elem} {t.name}[{len(t.values)}] = {{{values}}};\n"
                f"{lane} {t.name}_at(lanei i)\n{{\n    {lane} r;\n"
                f"    {elem} *o = ({elem} *)&r;\n    const int *k = (const int *)&i;\n"
                f"    for (int l = 0; l < CLBL_LANES; ++l)\n        o[l] = {t.name}[k[l]];\n"
                "    return r;\n}\n")

    def decl(self, d, indent: str = "    ") -> str:
        """A temporary, or a loop whose bounds differ per lane: it runs from the smallest lower
        to the largest upper bound, a lane adding only the iterations within its own."""
        if isinstance(d, CStateLoop):
            return self.state_loop(d, indent)
        if isinstance(d, CGuard):  # the fallback where a lane needs it
            inner = [self.decl(x, indent + "    ") for x in d.body]
            return "\n".join([
                *(f"{indent}{ty} {name} = {fmt(init)};" for ty, name, init in d.state),
                f"{indent}if (CLBL_ANY({fmt(d.bad)})) {{", *inner,
                *(f"{indent}    {name} = {fmt(self.select(d.bad, new, CName(name), _kind(ty)))};"
                  for (ty, name, _), new in zip(d.state, d.fallback)),
                f"{indent}}}"])
        if not isinstance(d, CLoop):
            return fmt_decl(d, indent=indent)
        i = f"{d.var}_i"
        inner = [self.decl(x, indent + "    ") for x in d.body]
        lo, hi = fmt(self._lane(d.lo, "int")), fmt(self._lane(d.hi, "int"))
        return "\n".join([
            f"{indent}{d.ty} {d.acc} = ({d.ty})(0);",
            f"{indent}for (int {i} = clbl_lane_min({lo}); {i} <= clbl_lane_max({hi}); ++{i}) {{",
            f"{indent}    const lanei {d.var} = (lanei)({i});",
            f"{indent}    const lanei {d.var}_live = ({d.var} >= {lo}) & ({d.var} <= {hi});",
            f"{indent}    if (!CLBL_ANY({d.var}_live))",
            f"{indent}        continue;",
            *inner,
            f"{indent}    {d.acc} += select(({d.ty})(0), {fmt(self._lane(d.value, 'float'))}, "
            f"{d.var}_live);",
            f"{indent}}}"])

    def state_loop(self, d: CStateLoop, indent: str) -> str:
        """Lanes run until every one has stopped: a lane that stopped keeps its state (the
        running mask ``_run``), and the loop ends once no lane runs."""
        run, k = f"{d.counter}_run", d.counter
        inner = [self.decl(x, indent + "    ") for x in d.body]
        keep = [f"{indent}    {name} = {fmt(self.select(CName(run), new, CName(name), _kind(ty)))};"
                for (ty, name, _), new in zip(d.state, d.next)]
        return "\n".join([
            *(f"{indent}{ty} {name} = {fmt(init)};" for ty, name, init in d.state),
            f"{indent}lanei {run} = (lanei)(-1);",
            f"{indent}for (int {k} = 0; {k} < {d.count}; ++{k}) {{", *inner, *keep,
            f"{indent}    {run} = select({run}, (lanei)(0), {fmt(self._lane(d.stop, 'bool'))});",
            f"{indent}    if (!CLBL_ANY({run}))", f"{indent}        break;", f"{indent}}}"])

    def function_text(self, name, params, ret_ty, decls, result) -> str:
        sig = ", ".join(f"{self.type_name(ty)} {p}" for p, ty in params)
        body = [self.decl(d) for d in decls] + [f"    return {fmt(self._lane(result, ret_ty))};"]
        return f"{self.type_name(ret_ty)} {name}({sig})\n{{\n" + "\n".join(body) + "\n}\n"

    def call(self, fn: str, args: list[CExpr], ty: str) -> CExpr:
        name = spell(fn, self.name, len(args))
        return CCall(name, tuple(self._lane(a, ty if fn != "sqrt" else "float") for a in args))


def _kind(lane: str) -> str:
    return {"lanef": "float", "laneu": "uint"}.get(lane, "int")


def lane_header(lanes: int, channels: int) -> str:
    """Typedefs and macros that make the harness independent of the lane count."""
    if lanes not in LANE_CHOICES:
        raise ValueError(f"lanes must be one of {LANE_CHOICES}, not {lanes}")
    v = "" if lanes == 1 else str(lanes)
    ids = "0" if lanes == 1 else "(lanei)(" + ", ".join(map(str, range(lanes))) + ")"
    lines = [
        "#pragma OPENCL FP_CONTRACT OFF",
        f"#define CLBL_LANES {lanes}",
        f"#define CLBL_CHANNELS {channels}",
        f"typedef float{v} lanef;",
        f"typedef int{v} lanei;",
        f"typedef uint{v} laneu;",  # wrapping integer hashes (Gabor noise)
        f"#define as_laneu as_uint{v}",
        f"#define as_lanei as_int{v}",
        f"#define as_lanef as_float{v}",
        f"#define convert_lanef_u convert_float{v}",
        "#define CLBL_ANY(m) ((m) != 0)" if lanes == 1 else "#define CLBL_ANY(m) any(m)",
        f"#define CLBL_LANE_IDS {ids}",
        f"#define convert_lanef convert_float{v}",
        f"#define convert_lanei convert_int{v}",
        # scalar comparisons give 1, vector ones -1; select needs the vector form
        "#define CLBL_NONZERO(x) ((x) != 0)" if lanes > 1 else
        "#define CLBL_NONZERO(x) ((x) != 0 ? -1 : 0)",
        *inputs.defines(),  # the input array's size and slots
    ]
    if lanes == 1:
        lines += ["#define CLBL_VLOAD(i, p) ((p)[i])", "#define CLBL_VLOADI(i, p) ((p)[i])",
                  "#define CLBL_VSTORE(x, i, p) ((p)[i] = (x))"]
    else:
        lines += [f"#define CLBL_VLOAD(i, p) vload{lanes}(i, p)",
                  f"#define CLBL_VLOADI(i, p) vload{lanes}(i, p)",
                  f"#define CLBL_VSTORE(x, i, p) vstore{lanes}(x, i, p)"]
    return "\n".join(lines) + "\n"


def shade_function(root: N.Expr, name: str = "clbl_shade") -> str:
    """The generated shader as an OpenCL function over lanes."""
    target = OpenCLTarget()
    code = lower(root, target)
    channels = T.size(root.ty)
    body = [target.decl(d) for d in code.decls]
    body += [f"    out[{i}] = {_as_float(fmt(x), root)};" for i, x in enumerate(code.outputs)]
    assert len(code.outputs) == channels
    return (f"inline void {name}(const lanef *in, __global const float *params, lanef *out)\n"
            "{\n" + "\n".join(body) + "\n}\n")


def _as_float(text: str, root: N.Expr) -> str:
    return text if T.is_float(root.ty) else f"convert_lanef({text})"


def kernel_file(name: str) -> str:
    return resources.files("clbl.kernels").joinpath(name).read_text()


def primitive_source(root: N.Expr) -> str:
    """The device-library functions (clbl.library) of the primitives and the library noise
    ``root`` uses, on lanes."""
    return library_source(primitive_functions(root) + library_noise(root), OpenCLTarget())


def library_program(names) -> str:
    """The lane runtime and the device-library functions ``names`` (after a lane header): what
    tests and benches call primitives from."""
    return prelude_source() + "\n" + library_source(names, OpenCLTarget())


#: noise functions whose hand-written lane code (kernels/noise.cl, kernels/bl_pnoise.cl) is
#: kept over the device library's print, by bench/noise_library.py (time of the print over the
#: hand-written code, PoCL, 16 lanes): bl_pnoise 1.24 (Gaussian) to 1.44 (box, tent), gabor
#: 1.16, bl_gabor 2.09.  The plain pnoise comes from the library (0.55).
HAND_WRITTEN_NOISE = {"clbl_gabor": "noise.cl", "clbl_bl_gabor": "noise.cl",
                      **{f"clbl_bl_{primitive_name('pnoise', k)}": "bl_pnoise.cl"
                         for k in KERNELS}}


def noise_files(root: N.Expr | None = None) -> list[str]:
    """The hand-written noise files ``root`` needs: noise.cl (Gabor, and the lattice helper
    bl_pnoise.cl shares), then bl_pnoise.cl where the pnoise rule was applied; none for a
    shader whose only noise is pnoise (the library's)."""
    if root is None:
        return ["noise.cl"]
    files = {HAND_WRITTEN_NOISE[n] for n in noise_functions(root) if n in HAND_WRITTEN_NOISE}
    return ["noise.cl"] + sorted(files - {"noise.cl"}) if files else []


def noise_source(root: N.Expr | None = None) -> str:
    """The permutation table (from clbl.noise, its one definition) and the hand-written noise
    files ``root`` needs (all of noise.cl for ``None``)."""
    files = noise_files(root)
    return (opencl_table() + "\n".join(kernel_file(f) for f in files)) if files else ""


def library_noise(root: N.Expr) -> list[str]:
    """The noise functions ``root`` takes from the device library on OpenCL."""
    return [n for n in noise_functions(root) if n not in HAND_WRITTEN_NOISE]


def prelude_source() -> str:
    """The lane runtime every program starts with: GLSL builtins (prelude.cl) and the lane
    erfc / Gaussian CDF (lanemath.cl) that the Gaussian primitives and the coverage strata share."""
    return "\n".join(kernel_file(f) for f in ("prelude.cl", "lanemath.cl"))


FOOTPRINT_INPUTS = ("sigma", "sigma_st")


def uses_footprint(root: N.Expr) -> bool:
    """Whether ``root`` reads the footprint (the ``sigma`` and ``sigma_st`` inputs
    band-limiting adds)."""
    return any(isinstance(e, N.Input) and e.name in FOOTPRINT_INPUTS for e in walk(root))


def program_source(root: N.Expr, lanes: int = DEFAULT_LANES) -> str:
    """A complete OpenCL program rendering the shader ``root``; band-limited
    primitive libraries are included only when used."""
    parts = [
        f"/* clbl codegen v{CODEGEN_VERSION} */",
        lane_header(lanes, T.size(root.ty)),
        # the footprint is computed only for shaders that read it (render.cl)
        f"#define CLBL_USES_FOOTPRINT {int(uses_footprint(root))}",
        prelude_source(),
        noise_source(root),
        primitive_source(root),
        header.opencl(),
        kernel_file("scene.cl"),
        "/* ---- generated shader ---- */",
        shade_function(root),
        kernel_file("render.cl"),
    ]
    return "\n".join(parts)


def source_key(source: str) -> str:
    return hashlib.sha256(source.encode()).hexdigest()[:16]
