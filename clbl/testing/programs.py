"""Random shader programs shaped like the grammar, to fuzz the type checker and elaborator.

Both generators are pure functions of an ``rng`` (:class:`clbl.testing.fuzz.Rng`):

* :class:`TypedProgram` -- programs that mostly type-check, so they reach the elaborator
  (constant folding, loop unrolling, helper inlining): every expression is built for a
  wanted type, with a small chance at every node of one of the wrong type, and literals and
  loop bounds at or past the limits;
* :class:`LooseProgram` -- syntactically plausible programs with random (mostly wrong)
  types, names, swizzles and signatures, for the type checker's errors.

Expressions come from tables of *forms*, one line each like grammar productions, so the
tables read as the language they generate: see :func:`fill`.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from typing import ClassVar

from clbl.builtins import ALIASES, BUILTINS
from clbl.lang import types as T
from clbl.testing.fuzz import (
    ARITH_OPS,
    ASSIGN_OPS,
    BUILTIN_NAMES,
    COMPARE_OPS,
    FIELDS,
    LITERALS,
    LOGIC_OPS,
    TYPES,
    Rng,
    chance,
)

_SLOT = re.compile(r"\{([^}]*)\}|\[([^\]]*)\]|<([^>]*)>")
VECTORS = ("vec2", "vec3", "vec4")
OF_SIZE = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}


def fill(rng: Rng, form: str, expand: Callable[[str], str]) -> str:
    """Expand a form left to right: ``[a b c]`` becomes one of the words, ``<a b c>`` an index
    by one of them (``[b]``), and ``{t u}`` ``expand`` of one of them (a sub-expression of that
    type).  A slot with a single word takes it without a draw, so the tables do not spend
    randomness."""
    def slot(m: re.Match) -> str:
        words = next(g for g in m.groups() if g is not None).split()
        word = words[0] if len(words) == 1 else rng.choice(words)
        if m[1] is not None:
            return expand(word)
        return f"[{word}]" if m[3] is not None else word
    return _SLOT.sub(slot, form)


def _words(names: Sequence[str]) -> str:
    return " ".join(names)


class LooseProgram:
    """Random programs shaped like the grammar, with random (often wrong) types."""

    def __init__(self, rng: Rng):
        self.rng = rng
        self.names = ["uv", "x", "v", "n"]

    def lit(self) -> str:
        if chance(self.rng, 15):
            return self.rng.choice(["true", "false"])
        return self.rng.choice(LITERALS)

    def _call(self, depth: int) -> str:
        fn = self.rng.choice(BUILTIN_NAMES + ["kernel", "select", "f", "g", "texture", "foo"])
        return f"{fn}({', '.join(self.expr(depth + 1) for _ in range(self.rng.randint(0, 3)))})"

    def _construct(self, depth: int) -> str:
        ty = self.rng.choice(TYPES)
        return f"{ty}({', '.join(self.expr(depth + 1) for _ in range(self.rng.randint(0, 4)))})"

    FORMS = (f"({{e}} [{_words(ARITH_OPS + COMPARE_OPS + LOGIC_OPS)}] {{e}})", "[- + !]{e}",
             _call, _construct, f"({{e}}).[{_words(FIELDS)}]", "({e} ? {e} : {e})", "int({e})",
             "{e} [* / %] {e}")

    def expr(self, depth: int = 0) -> str:
        rng = self.rng
        if depth > 3 or chance(rng, 25):
            kind = rng.randrange(3)  # a literal, a name or a swizzle of one
            if kind == 0:
                return self.lit()
            name = rng.choice(self.names)
            return name if kind == 1 else f"{name}.{rng.choice(FIELDS)}"
        form = rng.choice(self.FORMS)
        if callable(form):
            return form(self, depth)
        return fill(rng, str(form), lambda _: self.expr(depth + 1))

    def _decl(self, depth: int) -> str:
        name = self.rng.choice(["a", "b", "x", "t", "kernel", "select", "true_color"])
        self.names.append(name)
        const = "" if chance(self.rng, 80) else "const "
        return f"{const}{self.rng.choice(TYPES)} {name} = {self.expr()};"

    def _assign(self, depth: int) -> str:
        rng = self.rng
        target = rng.choice(self.names) + ("" if chance(rng, 60) else "." + rng.choice(FIELDS))
        # "%" too: `x % e;` is an expression statement that only looks like an assignment
        return f"{target} {rng.choice(['%'] + ASSIGN_OPS)} {self.expr()};"

    def _if(self, depth: int) -> str:
        other = "" if chance(self.rng, 50) else f" else {self.block(depth + 1)}"
        return f"if ({self.expr()}) {self.block(depth + 1)}{other}"

    def _for(self, depth: int) -> str:
        rng = self.rng
        counter = rng.choice(["i", "j"])
        ty = rng.choice(["int", "float", "int", "bool"])
        start, bound = rng.choice(LITERALS), rng.choice(LITERALS + ["N", "x", "i"])
        cmp = rng.choice(["<", "<=", ">", ">=", "!=", "=="])
        step = rng.choice([f"{counter}++", f"{counter}--", f"{counter} += {self.lit()}",
                           f"{counter} -= 1", f"{counter} *= 2", "x += 1.0"])
        self.names.append(counter)
        body = self.block(depth + 1)
        self.names.remove(counter)
        return f"for ({ty} {counter} = {start}; {counter} {cmp} {bound}; {step}) {body}"

    SIMPLE = (_decl, _assign,
              lambda self, d: f"{self.rng.choice(self.names)}{self.rng.choice(['++', '--'])};",
              lambda self, d: f"return {self.expr()};", lambda self, d: f"{self.expr()};")
    STATEMENTS = SIMPLE + (_if, _if, _for, _for)

    def stmt(self, depth: int = 0) -> str:
        return self.rng.choice(self.STATEMENTS if depth < 2 else self.SIMPLE)(self, depth)

    def block(self, depth: int) -> str:
        return "{ " + " ".join(self.stmt(depth) for _ in range(self.rng.randint(0, 3))) + " }"

    def program(self) -> str:
        rng = self.rng
        parts = []
        if not chance(rng, 60):
            parts.append(f"const {rng.choice(TYPES)} N = {self.expr(2)};")
        if not chance(rng, 60):
            self.names = ["a0", "a1"]
            parts.append(f"{rng.choice(TYPES + ['void'])} f({rng.choice(TYPES)} a0, "
                         f"{rng.choice(TYPES)} a1) {{ {self.stmt(1)} return {self.expr()}; }}")
        self.names = ["uv", "x", "v", "n", "N"]
        body = " ".join(self.stmt() for _ in range(rng.randint(1, 5)))
        ret = rng.choice(["float", "float", "vec3", "vec2", "int"])
        params = rng.choice(["vec2 uv", "vec2 uv, float time", "vec2 uv, vec3 normal",
                             "vec3 uv", "vec2 st", ""])
        final = self.expr() if chance(rng, 90) else ""
        parts.append(f"{ret} shade({params}) {{ float x = uv.x; vec3 v = vec3(uv, 1.0); "
                     f"int n = 3; {body} return {final}; }}")
        return "\n".join(parts)


class TypedProgram:
    """Random programs that mostly type-check (so they reach the elaborator), with a
    small chance (``wrong`` percent) at every node of an expression of the wrong type.

    In the forms, ``T`` stands for the wanted type, and ``S`` (a scalar) and ``V`` (a
    vector) for a type drawn once per form, so both sides of a comparison or of a dot
    product agree."""

    #: the one-argument componentwise builtins and their HLSL aliases (clbl.builtins)
    FLOAT_FNS = tuple(n for n, b in BUILTINS.items() if ("G", "G") in b.signatures
                      and not b.geometric and not b.vector_args) + tuple(
        a for a, n in ALIASES.items() if ("G", "G") in BUILTINS[n].signatures
        and a != "atan2")  # (HLSL's atan2 takes two)
    FLOATS = ("0.0", "1.0", "0.5", ".25", "2.", "3.0", "10.0", "1e3", "1e30", "1e38", "3.4e38",
              "1e39", "1e-45", "0.1", "1.0f")
    INTS = ("0", "1", "2", "3", "7", "16", "4096", "2147483647", "0x7FFFFFFF", "1u", "08")
    TYPE_VARS: ClassVar[dict[str, tuple[str, ...]]] = {"S": ("float", "int"), "V": VECTORS}

    def __init__(self, rng: Rng, wrong: int = 2):
        self.rng, self.wrong = rng, wrong
        self.vars: dict[str, str] = {}
        self.fixed: set[str] = set()  # consts and loop counters: not assignable
        self.helper: list[str] | None = None  # parameter types of a float helper(...)
        self.fresh = 0
        self.in_loop = self.in_switch = False

    def pick_var(self, ty: str) -> str | None:
        names = [n for n, t in self.vars.items() if t == ty]
        return self.rng.choice(names) if names else None

    def leaf(self, ty: str, depth: int) -> str:
        rng = self.rng
        if ty == "float":
            kind = rng.randrange(3)
            if kind == 0:
                return rng.choice(self.FLOATS)
            if kind == 1:
                return self.pick_var("float") or "1.0"
            vec = rng.choice(VECTORS)
            return f"{self.pick_var(vec) or vec + '(1.0)'}.{rng.choice('xy')}"
        if ty == "int":
            return rng.choice([*self.INTS, self.pick_var("int") or "1"])
        if ty == "bool":
            return rng.choice(["true", "false", self.pick_var("bool") or "true"])
        return self.pick_var(ty) or f"{ty}({self.expr('float', depth + 1)})"

    def _helper_call(self, ty: str, depth: int) -> str:
        if self.helper is None:
            return self._fill("-({T})", ty, depth)
        return f"helper({', '.join(self.expr(p, depth + 1) for p in self.helper)})"

    def _construct(self, ty: str, depth: int) -> str:
        parts, left = [], int(ty[-1])
        while left:
            m = self.rng.randint(1, min(left, 3))
            parts.append(self.expr(OF_SIZE[m], depth + 1))
            left -= m
        return f"{ty}({', '.join(parts)})"

    def _swizzle(self, ty: str, depth: int) -> str:
        rng = self.rng
        src = rng.choice(VECTORS)
        letters = rng.choice(["xyzw", "rgba", "stpq"])[: int(src[-1])]
        fields = "".join(rng.choice(letters) for _ in range(int(ty[-1])))
        return f"({self.expr(src, depth + 1)}).{fields}"

    MATRIX_FORMS = ("({T} [+ - * /] {T float})", "-{T}", "[transpose inverse]({T})",
                    "matrixCompMult({T}, {T})", "({bool} ? {T} : {T})")
    VECTOR_FORMS = (_construct, "({T} [+ - * /] {T float int})",
                    "[fract floor abs sin normalize saturate]({T})", "mix({T}, {T}, {T float})",
                    _swizzle, "({bool} ? {T} : {T})", "clamp({T}, {float}, {float})")
    FORMS: ClassVar[dict[str, tuple]] = {
        "float": ("({T} [+ - * /] {float int})", f"[{_words(FLOAT_FNS)}]({{T}})",
                  "[mix clamp smoothstep lerp]({T}, {T}, {T})",
                  "[mod min max step pow atan]({T}, {T})", "dot({V}, {V})", "length({V})",
                  "distance({V}, {V})", "{V}.[x y r s]", "float({int bool float vec3})",
                  "({bool} ? {T} : {float int})", _helper_call, "-({T})",
                  "determinant({mat2 mat3})", "{mat2}<0 1><1 n>", "{V}<0 1 n>",
                  "float({uint})", "uintBitsToFloat(({uint} >> 9u) | 0x3f800000u)",
                  "vec2({ivec2}).[x y]", "[dFdx dFdy fwidth]({T})", "P({vec2}, {T}).b",
                  "float[3]({T}, {T}, {T})<0 2 n>"),
        "int": ("({T} [+ - * / %] {T})", "int({float float bool int uint})", "[abs sign]({T})",
                "[min max]({T}, {T})", "clamp({T}, {T}, {T})", "-({T})",
                "({T} [& | ^] {T})", "({T} [<< >>] {int uint})", "~{T}", "{ivec2}.[x y]",
                "floatBitsToInt({float})"),
        "uint": ("({T} [+ - * / % & | ^] {T int})", "({T} [<< >>] [1u 3u 16u 28u])", "({T} [<< >>] {int})",
                 "uint({int float})", "[747796405u 0xffffffffu 2891336453u 1u]", "~{T}",
                 "floatBitsToUint({float})", "({bool} ? {T} : {T})"),
        "ivec2": ("ivec2({vec2})", "({T} [+ - * & ^] {T int})", "({T} [<< >>] {int})",
                  "{T}.yx", "ivec2({int}, {int})", "-{T}"),
        "bool": ("({S} [< <= > >= == !=] {S})", "({T} [&& ||] {T})", "!{T}",
                 "bool({float int})", "({T} == {T})"),
        "vec2": (*VECTOR_FORMS, "({mat2} * {T})", "({T} * {mat2})", "{mat2}<0 1 n>",
                 "P({T}, {float}).a"),
        "vec3": (*VECTOR_FORMS, "cross({T}, {T})", "({mat3} * {T})", "{mat3}<0 2 n>"),
        "vec4": VECTOR_FORMS,
        "mat2": MATRIX_FORMS + ("mat2({vec2}, {vec2})", "mat2({float}, {float}, {vec2})",
                                "outerProduct({vec2}, {vec2})", "mat2({mat3})", "mat2({float})"),
        "mat3": MATRIX_FORMS + ("mat3({vec3}, {vec3}, {vec3})", "mat3({mat2})", "mat3({float})"),
    }

    def expr(self, ty: str, depth: int = 0) -> str:
        rng = self.rng
        if not chance(rng, 100 - self.wrong):
            ty = rng.choice(TYPES)
        if depth > 4 or chance(rng, 30):
            return self.leaf(ty, depth)
        form = rng.choice(self.FORMS[ty])
        return form(self, ty, depth) if callable(form) else self._fill(form, ty, depth)

    def _fill(self, form: str, ty: str, depth: int) -> str:
        bound = {"T": ty}

        def expand(t: str) -> str:
            if t in self.TYPE_VARS and t not in bound:
                bound[t] = self.rng.choice(self.TYPE_VARS[t])
            return self.expr(bound.get(t, t), depth + 1)
        return fill(self.rng, form, expand)

    def _decl(self, ret: str, depth: int) -> str:
        rng = self.rng
        ty = rng.choice(TYPES)
        self.fresh += 1
        name = rng.choice(["a", "b", "t", "acc", "kernel", "select", "float16", "global",
                           "true_color", "q"]) + str(self.fresh)
        const = not chance(rng, 90)
        decl = f"{'const ' if const else ''}{ty} {name} = {self.expr(ty)};"
        self.vars[name] = ty
        if const:
            self.fixed.add(name)
        return decl

    def _assign(self, ret: str, depth: int) -> str:
        rng = self.rng
        name = rng.choice([n for n in self.vars if n not in self.fixed] or ["x"])
        ty = self.vars.get(name, "float")
        if T.is_matrix(ty) and not chance(rng, 50):
            n = T.columns(ty)
            if chance(rng, 50):
                return f"{name}[{rng.randrange(n)}] = {self.expr(OF_SIZE[n])};"
            return f"{name}[{rng.randrange(n)}][{rng.choice(['0', 'n'])}] += {self.expr('float')};"
        if ty in VECTORS and not chance(rng, 50):
            size = int(ty[-1])
            fields = "".join(rng.sample("xyzw"[:size], rng.randint(1, size)))
            value = self.expr(OF_SIZE[len(fields)])
            return f"{name}.{fields} {rng.choice(['=', '+=', '*='])} {value};"
        return f"{name} {rng.choice(['=', '=', '+=', '-=', '*=', '/='])} {self.expr(ty)};"

    def _step(self, ret: str, depth: int) -> str:
        names = [n for n, t in self.vars.items() if t in ("int", "float", "vec2", "vec3")
                 and n not in self.fixed]
        name = self.rng.choice(names) if names else "x"
        return self.rng.choice([f"{name}++", f"{name}--", f"++{name}", f"--{name}"]) + ";"

    def _if(self, ret: str, depth: int) -> str:
        other = "" if chance(self.rng, 50) else f" else {self.block(ret, depth + 1)}"
        return f"if ({self.expr('bool')}) {self.block(ret, depth + 1)}{other}"

    def _for(self, ret: str, depth: int) -> str:
        rng = self.rng
        self.fresh += 1
        c = f"i{self.fresh}"
        ty = rng.choice(["int", "int", "float"])
        start = rng.choice(["0", "1", "0", "-2", "N"])
        # Rarely a bound past the unrolling budget or int range, or not a constant at all;
        # now and then one past UNROLL_LIMITS[0], so the loop stays a loop (clbl.ir.loops).
        bound = rng.choice(["3", "4", "2", "0", "5.5", "N", "N + 1", "6", "8", "1", "70"]
                           if chance(rng, 95)
                           else ["4095", "4096", "4097", "1e30", "2147483647", "x"])
        cmp = rng.choice(["<", "<", "<=", "!="])
        steps = [f"{c}++", f"{c} += 1", f"{c} += 2"] + ([f"{c} += 0.5"] if ty == "float" else [])
        step = f"{c}++" if cmp == "!=" else rng.choice(steps)
        if not chance(rng, 80):  # count down
            start, bound, cmp, step = bound, start, ">", f"{c}--"
        self.vars[c] = ty
        self.fixed.add(c)
        outer = self.in_loop, self.in_switch
        self.in_loop, self.in_switch = True, False
        body = self.block(ret, depth + 1)
        self.in_loop, self.in_switch = outer
        del self.vars[c]
        self.fixed.discard(c)
        return f"for ({ty} {c} = {start}; {c} {cmp} {bound}; {step}) {body}"

    def _switch(self, ret: str, depth: int) -> str:
        """A switch on an int: cases of one or two labels, fall-through, maybe a default."""
        rng = self.rng
        labels = rng.sample(["-1", "0", "1", "2", "3", "N"], rng.randint(1, 4))
        clauses = []
        while labels:
            take = [labels.pop() for _ in range(min(len(labels), rng.choice([1, 1, 2])))]
            clauses.append(" ".join(f"case {v}:" for v in take))
        if chance(rng, 60):
            clauses.insert(rng.randint(0, len(clauses)), "default:")
        outer = self.in_loop, self.in_switch
        self.in_loop = self.in_switch = True
        parts = []
        for head in clauses:
            saved = dict(self.vars)
            stmts = " ".join(self.stmt(ret, depth + 1) for _ in range(rng.randint(0, 2)))
            self.vars = saved
            parts.append(f"{head} {stmts}" + (" break;" if chance(rng, 60) else ""))
        self.in_loop, self.in_switch = outer
        return f"switch ({self.expr('int')}) {{ {' '.join(parts)} }}"

    def _leave(self, ret: str, depth: int) -> str:
        """break or continue, where a loop is running (mostly under a condition); in a switch
        only break (a continue there is refused)."""
        if not self.in_loop:
            return ";"
        word = "break" if self.in_switch else self.rng.choice(["break", "continue"])
        return f"{word};" if not chance(self.rng, 70) else f"if ({self.expr('bool')}) {word};"

    SIMPLE = (_decl, _decl, _assign, _step, lambda self, ret, d: f"return {self.expr(ret)};",
              lambda self, ret, d: ";", _leave)
    STATEMENTS = SIMPLE + (_if, _if, _for, _for, _switch)

    def stmt(self, ret: str, depth: int = 0) -> str:
        return self.rng.choice(self.STATEMENTS if depth < 3 else self.SIMPLE)(self, ret, depth)

    def block(self, ret: str, depth: int) -> str:
        saved = dict(self.vars)
        body = " ".join(self.stmt(ret, depth) for _ in range(self.rng.randint(1, 3)))
        self.vars = saved
        return "{ " + body + " }"

    def _helper(self, globals_: dict[str, str]) -> tuple[str, str, list[str]]:
        """A helper function's text, return type and parameter types."""
        rng = self.rng
        params = [rng.choice(["float", "vec2", "vec3", "int"]) for _ in range(rng.randint(0, 2))]
        ret = rng.choice(["float", "float", "vec3", "int"])
        self.vars = {**globals_, **{f"p{i}": t for i, t in enumerate(params)}}
        body = " ".join(self.stmt(ret, 1) for _ in range(rng.randint(0, 3)))
        plist = ", ".join(f"{t} p{i}" for i, t in enumerate(params))
        return f"{ret} helper({plist}) {{ {body} return {self.expr(ret)}; }}", ret, params

    def program(self) -> str:
        rng = self.rng
        parts = ["const int N = 3;", "const float K = 0.5;", "struct P { vec2 a; float b; };"]
        self.vars, self.fixed = {"N": "int", "K": "float"}, {"N", "K"}
        if not chance(rng, 50):
            ty = rng.choice(["float", "vec3", "int"])
            parts.append(f"const {ty} G = {self.expr(ty, 2)};")
            self.vars["G"] = ty
            self.fixed.add("G")
        globals_ = dict(self.vars)
        helper = None if chance(rng, 50) else self._helper(globals_)
        ret = rng.choice(["float", "vec3"])
        self.vars = {**globals_, "uv": "vec2", "x": "float", "v": "vec3", "n": "int",
                     "time": "float"}
        call = ""
        if helper:
            text, helper_ret, params = helper
            parts.append(text)
            # Any helper is called once in a statement; a float one also in expressions.
            args = ", ".join(self.expr(p) for p in params)
            call = {"float": "x +=", "vec3": "v =", "int": "n ="}[helper_ret] + f" helper({args});"
            self.helper = params if helper_ret == "float" else None
        body = " ".join(self.stmt(ret) for _ in range(rng.randint(1, 6)))
        parts.append(f"{ret} shade(vec2 uv, float time) {{ float x = uv.x; "
                     f"vec3 v = vec3(uv, time); int n = int(x * 8.0); {call} {body} "
                     f"return {self.expr(ret)}; }}")
        return "\n".join(parts)


def gen_grammar(rng: Rng) -> str:
    """A random program: mostly a :class:`TypedProgram`, else a :class:`LooseProgram`."""
    if chance(rng, 80):
        return TypedProgram(rng).program()
    return LooseProgram(rng).program()
