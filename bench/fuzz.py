"""Fuzz the shader front end (parse + type check + elaborate).

    python bench/fuzz.py [--cases N] [--seed S] [--json PATH]

Feeds ``clbl.shader.from_source`` three kinds of generated input, drawn with a
seeded :class:`random.Random` (no hypothesis, so a run is reproducible from
its seed alone):

* ``mutate``  -- the shaders in ``shaders/`` plus a few inline valid ones,
  with characters or tokens deleted, inserted, duplicated, swapped or
  replaced, lines spliced in from other shaders, and keywords, operators and
  extreme literals inserted;
* ``tokens``  -- random streams of the language's tokens and some junk, bare
  or wrapped in an entry function;
* ``grammar`` -- random, syntactically plausible programs (random types,
  operators, builtins, loops, swizzles and extreme literals) that reach the
  type checker and the elaborator.

Every outcome is counted: accepted, :class:`ShaderError` by kind, and any
other exception (a front-end bug: the contract is ShaderError only).  A case
running longer than ``--case-timeout`` seconds is counted as a ``timeout``
failure.  ShaderErrors that are not properly located (no span, a span outside
the file, or a text that does not show the span's source line and a caret) are
counted too, for information.  Prints a table and the first few failures with
their traceback, writes JSON (default ``out/bench/fuzz.json``), and exits 1
when any case failed with something other than a ShaderError.
"""

from __future__ import annotations

import argparse
import collections
import json
import random
import re
import signal
import sys
import time
import traceback
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from clbl.lang import ShaderError
from clbl.shader import from_source

# --- corpus -------------------------------------------------------------------------------

INLINE_SHADERS = [
    # every statement kind, aliases, swizzle assignment, helpers, nested loops, early return
    """
const float SCALE = 4.0;
const int N = 3, M = N + 1;
const vec3 TINT = vec3(0.9, 0.7, 0.4);

float band(float x, float w) {
    float f = frac(x * SCALE);
    if (f < w) return 1.0;
    else if (f > 1.0 - w) { return 0.5; }
    return 0.0;
}

vec3 shade(vec2 uv, vec3 normal, vec3 light_dir, float time) {
    vec3 c = vec3(0.0);
    float acc = 0.0;
    int k = 0;
    for (int i = 0; i < N; i++) {
        for (float t = 0.0; t < 1.0; t += 0.5) {
            acc += band(uv.x + float(i) * 0.25 + t, 0.1);
            k++;
        }
    }
    c.rg = vec2(acc, saturate(dot(normal, light_dir)));
    c.b = lerp(0.2, 0.8, step(0.5, uv.y));
    c *= TINT;
    --k;
    bool far = length(uv) > 2.0 && !(k == 0) || time < 0.0;
    if (far) { return c.bgr; }
    c -= 0.1;
    c /= 1.5;
    return far ? vec3(1.0) : clamp(c, 0.0, 1.0);
}
""",
    """
float shade(vec2 uv, float time)
{
    int cells = int(floor(uv.x * 8.0)) + int(floor(uv.y * 8.0));
    int parity = cells % 2;
    float wave = sin(uv.x * 6.2831 + time) * 0.5 + 0.5;
    float r = parity == 0 ? wave : 1.0 - wave;
    for (int i = 8; i > 0; i -= 2) { r = mix(r, smoothstep(0.2, 0.8, r), 0.25); }
    return r;
}
""",
    """
vec3 shade(vec3 position, vec3 normal, vec3 view_dir, vec3 light_dir)
{
    vec3 n = normalize(normal);
    vec3 h = normalize(light_dir + view_dir);
    float diff = max(dot(n, light_dir), 0.0);
    float spec = pow(max(dot(n, h), 0.0), 32.0);
    vec4 q = vec4(position, 1.0);
    q.xyz = cross(n, h);
    float d = distance(position, vec3(0.0)) + abs(q.w) + mod(q.x, 2.0);
    return vec3(diff) + spec * vec3(1.0, 0.9, 0.8) + 0.01 * fract(d);
}
""",
    """
float shade(vec2 uv)
{
    float ss = fract(10.0 * uv.s) - 0.5;
    float tt = fract(10.0 * uv.t) - 0.5;
    int big = 2147483647;
    int q = -7 / 2 + 7 % 3 + big / 1000000;
    float m = min(ss, tt) + max(1, 2) + float(q) * 0.0;
    return step(ss * ss + tt * tt, 0.2) + 0.0 * m;
}
""",
]


def shader_corpus() -> list[str]:
    files = sorted((ROOT / "shaders").glob("*.glsl"))
    return [f.read_text() for f in files] + INLINE_SHADERS


# --- vocabulary ---------------------------------------------------------------------------

TYPES = ["float", "int", "bool", "vec2", "vec3", "vec4"]
KEYWORDS = ["const", "in", "void", "true", "false", "if", "else", "for", "return"] + TYPES
UNSUPPORTED = ["while", "do", "break", "continue", "switch", "case", "discard", "struct",
               "uniform", "out", "inout", "sampler2D", "double", "uint", "precision", "highp",
               "layout", "mat3", "ivec2", "bvec4", "texture", "dFdx", "gl_FragCoord", "a__b"]
NAMES = ["uv", "position", "normal", "light_dir", "view_dir", "time", "shade", "x", "y", "i",
         "j", "k", "c", "f", "g", "N", "SCALE", "sin", "cos", "floor", "fract", "frac", "lerp",
         "saturate", "mix", "step", "smoothstep", "dot", "cross", "length", "normalize",
         "clamp", "min", "max", "abs", "mod", "pow", "atan", "kernel", "select", "float16",
         "global", "true_color", "constant", "incase"]
FIELDS = ["x", "y", "z", "w", "xy", "yx", "xyz", "rgb", "rgba", "st", "xx", "xq", "zw",
          "xyzw", "xxxxx", "s", "q", "bgr", "xg"]
NUMBERS = ["0", "1", "2", "3", "7", "0.0", "1.0", "0.5", ".5", "2.", "1e3", "1e30", "1e38",
           "1e39", "3.4e38", "1e-45", "1.0f", "0x10", "0xFFFFFFFF", "0x7FFFFFFF", "1u",
           "2147483647", "2147483648", "4294967296", "99999999999999999999", "4096", "4097",
           "08", "1e", "0x"]
OPERATORS = ["+", "-", "*", "/", "%", "=", "+=", "-=", "*=", "/=", "++", "--", "==", "!=",
             "<", "<=", ">", ">=", "&&", "||", "!", "?", ":"]
PUNCT = ["(", ")", "{", "}", ";", ",", "."]
JUNK = ["@", "`", "#", "#version 330", "[", "]", "[0]", "^", "&", "|", "~", '"', "'", "$",
        "\\", "é", "\x00", "\t", "\r", "/*", "*/", "//", "\n", "/* c */", "\u2028", "\x0b"]
VOCAB = KEYWORDS + UNSUPPORTED + NAMES + NUMBERS + OPERATORS + PUNCT
ALL_TOKENS = VOCAB + JUNK

TOKEN_RE = re.compile(r"\s+|//[^\n]*|/\*|\*/|[A-Za-z_]\w*|(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
                      r"[fFuU]?|\+\+|--|&&|\|\||[-+*/=!<>]=|.", re.DOTALL)
NUMBER_RE = re.compile(r"^(?:\d+\.?\d*|\.\d+)")


def tokenize(source: str) -> list[str]:
    """Split source into tokens, whitespace kept, so ``"".join`` gives it back."""
    return TOKEN_RE.findall(source)


# --- strategies -----------------------------------------------------------------------------

def _char(rng: random.Random) -> str:
    r = rng.random()
    if r < 0.6:
        return rng.choice("abcxyz_019 .;,(){}+-*/%=<>!&|?:#@`[]^~\"'\\\n\t")
    if r < 0.8:
        return chr(rng.randrange(32, 127))
    return rng.choice(["\x00", "é", "\u2028", "\r", "\x0b", "\ufeff", "𝑥"])


def mutate_chars(src: str, rng: random.Random) -> str:
    s = list(src)
    for _ in range(rng.randint(1, 4)):
        n = len(s)
        op = rng.randrange(5)
        i = rng.randrange(n + 1) if n else 0
        if op == 0 and n:  # delete
            del s[min(i, n - 1)]
        elif op == 1:  # insert
            s.insert(i, _char(rng))
        elif op == 2 and n:  # duplicate a span
            j = min(n, i + rng.randint(1, 12))
            s[i:i] = s[i:j]
        elif op == 3 and n > 1:  # swap two characters
            a, b = rng.randrange(n), rng.randrange(n)
            s[a], s[b] = s[b], s[a]
        elif n:  # replace
            s[min(i, n - 1)] = _char(rng)
    return "".join(s)


def mutate_tokens(src: str, rng: random.Random) -> str:
    toks = tokenize(src)
    for _ in range(rng.randint(1, 4)):
        idx = [k for k, t in enumerate(toks) if not t.isspace()] or [0]
        n = len(toks)
        i = rng.choice(idx) if toks else 0
        op = rng.randrange(7)
        if op == 0 and toks:  # delete a token
            del toks[i]
        elif op == 1:  # insert a vocabulary token
            toks.insert(i, rng.choice([" ", ""]) + rng.choice(ALL_TOKENS) + " ")
        elif op == 2 and toks:  # duplicate a run of tokens
            j = min(n, i + rng.randint(1, 8))
            toks[i:i] = toks[i:j]
        elif op == 3 and len(idx) > 1:  # swap two tokens
            a, b = rng.choice(idx), rng.choice(idx)
            toks[a], toks[b] = toks[b], toks[a]
        elif op == 4 and toks:  # replace with a keyword / operator / junk
            toks[i] = rng.choice(ALL_TOKENS)
        elif op == 5:  # replace a number with an extreme literal
            nums = [k for k, t in enumerate(toks) if NUMBER_RE.match(t)]
            if nums:
                toks[rng.choice(nums)] = rng.choice(NUMBERS)
        elif toks:  # replace a name with another name
            names = [k for k, t in enumerate(toks) if re.match(r"[A-Za-z_]", t)]
            if names:
                toks[rng.choice(names)] = rng.choice(NAMES + KEYWORDS + UNSUPPORTED)
    return "".join(toks)


def splice_lines(src: str, rng: random.Random, corpus: list[str]) -> str:
    lines = src.split("\n")
    other = rng.choice(corpus).split("\n")
    piece = other[rng.randrange(len(other)):][: rng.randint(1, 4)]
    i = rng.randrange(len(lines) + 1)
    if rng.random() < 0.5 and i < len(lines):
        lines[i:i + len(piece)] = piece  # overwrite
    else:
        lines[i:i] = piece  # insert
    if rng.random() < 0.2 and len(lines) > 1:  # and maybe drop a line
        del lines[rng.randrange(len(lines))]
    return "\n".join(lines)


def gen_mutate(rng: random.Random, corpus: list[str]) -> str:
    src = rng.choice(corpus)
    for _ in range(rng.randint(1, 3)):
        r = rng.random()
        if r < 0.3:
            src = mutate_chars(src, rng)
        elif r < 0.8:
            src = mutate_tokens(src, rng)
        else:
            src = splice_lines(src, rng, corpus)
    return src


def gen_tokens(rng: random.Random) -> str:
    pool = ALL_TOKENS if rng.random() < 0.5 else VOCAB
    toks = [rng.choice(pool) for _ in range(rng.randint(0, 40))]
    body = "".join(t + rng.choice([" ", " ", "", "\n"]) for t in toks)
    r = rng.random()
    if r < 0.35:
        return body
    if r < 0.7:
        return "float shade(vec2 uv) {\n" + body + "\nreturn 0.0;\n}\n"
    return "float shade(vec2 uv) {\nreturn " + body + ";\n}\n"


class _Grammar:
    """Random programs shaped like the grammar, with random (often wrong) types."""

    def __init__(self, rng: random.Random):
        self.rng = rng
        self.names = ["uv", "x", "v", "n"]

    def lit(self) -> str:
        r = self.rng.random()
        if r < 0.15:
            return self.rng.choice(["true", "false"])
        return self.rng.choice(NUMBERS[:26])

    def expr(self, depth: int = 0) -> str:
        rng = self.rng
        if depth > 3 or rng.random() < 0.25:
            return rng.choice([self.lit(), rng.choice(self.names),
                               rng.choice(self.names) + "." + rng.choice(FIELDS)])
        k = rng.randrange(8)
        e = lambda: self.expr(depth + 1)
        if k == 0:
            return f"({e()} {rng.choice(OPERATORS[:5] + OPERATORS[12:20])} {e()})"
        if k == 1:
            return f"{rng.choice(['-', '+', '!'])}{e()}"
        if k == 2:
            fn = rng.choice(NAMES[17:40] + ["f", "g", "texture", "foo"])
            return f"{fn}({', '.join(e() for _ in range(rng.randint(0, 3)))})"
        if k == 3:
            ty = rng.choice(TYPES)
            return f"{ty}({', '.join(e() for _ in range(rng.randint(0, 4)))})"
        if k == 4:
            return f"({e()}).{rng.choice(FIELDS)}"
        if k == 5:
            return f"({e()} ? {e()} : {e()})"
        if k == 6:
            return f"int({e()})"
        return f"{e()} {rng.choice(['*', '/', '%'])} {e()}"

    def stmt(self, depth: int = 0) -> str:
        rng = self.rng
        k = rng.randrange(9 if depth < 2 else 5)
        if k == 0:
            name = rng.choice(["a", "b", "x", "t", "kernel", "select", "true_color"])
            self.names.append(name)
            const = "const " if rng.random() < 0.2 else ""
            return f"{const}{rng.choice(TYPES)} {name} = {self.expr()};"
        if k == 1:
            target = rng.choice(self.names) + (("." + rng.choice(FIELDS)) if rng.random() < 0.4
                                               else "")
            return f"{target} {rng.choice(OPERATORS[4:10])} {self.expr()};"
        if k == 2:
            return f"{rng.choice(self.names)}{rng.choice(['++', '--'])};"
        if k == 3:
            return f"return {self.expr()};"
        if k == 4:
            return f"{self.expr()};"
        if k in (5, 6):
            other = f" else {self.block(depth + 1)}" if rng.random() < 0.5 else ""
            return f"if ({self.expr()}) {self.block(depth + 1)}{other}"
        counter = rng.choice(["i", "j"])
        ty = rng.choice(["int", "float", "int", "bool"])
        start, bound = rng.choice(NUMBERS[:26]), rng.choice(NUMBERS[:26] + ["N", "x", "i"])
        cmp = rng.choice(["<", "<=", ">", ">=", "!=", "=="])
        step = rng.choice([f"{counter}++", f"{counter}--", f"{counter} += {self.lit()}",
                           f"{counter} -= 1", f"{counter} *= 2", "x += 1.0"])
        self.names.append(counter)
        body = self.block(depth + 1)
        self.names.remove(counter)
        return f"for ({ty} {counter} = {start}; {counter} {cmp} {bound}; {step}) {body}"

    def block(self, depth: int) -> str:
        return "{ " + " ".join(self.stmt(depth) for _ in range(self.rng.randint(0, 3))) + " }"

    def program(self) -> str:
        rng = self.rng
        parts = []
        if rng.random() < 0.4:
            parts.append(f"const {rng.choice(TYPES)} N = {self.expr(2)};")
        if rng.random() < 0.4:
            self.names = ["a0", "a1"]
            parts.append(f"{rng.choice(TYPES + ['void'])} f({rng.choice(TYPES)} a0, "
                         f"{rng.choice(TYPES)} a1) {{ {self.stmt(1)} return {self.expr()}; }}")
        self.names = ["uv", "x", "v", "n", "N"]
        body = " ".join(self.stmt() for _ in range(rng.randint(1, 5)))
        ret = rng.choice(["float", "float", "vec3", "vec2", "int"])
        params = rng.choice(["vec2 uv", "vec2 uv, float time", "vec2 uv, vec3 normal",
                             "vec3 uv", "vec2 st", ""])
        final = self.expr() if rng.random() < 0.9 else ""
        parts.append(f"{ret} shade({params}) {{ float x = uv.x; vec3 v = vec3(uv, 1.0); "
                     f"int n = 3; {body} return {final}; }}")
        return "\n".join(parts)


class _Typed:
    """Random programs that mostly type-check (so they reach the elaborator), with a
    small chance at every node of an expression of the wrong type."""

    FLOAT_FNS = ("sin", "cos", "floor", "fract", "frac", "abs", "saturate", "sqrt", "exp",
                 "log", "sign", "ceil", "trunc", "tan", "asin", "acos", "atan", "exp2", "log2",
                 "inversesqrt", "radians", "degrees")
    FLOATS = ("0.0", "1.0", "0.5", ".25", "2.", "3.0", "10.0", "1e3", "1e30", "1e38", "3.4e38",
              "1e39", "1e-45", "0.1", "1.0f")
    INTS = ("0", "1", "2", "3", "7", "16", "4096", "2147483647", "0x7FFFFFFF", "1u", "08")

    def __init__(self, rng: random.Random, wrong: float = 0.02):
        self.rng, self.wrong = rng, wrong
        self.vars: dict[str, str] = {}
        self.counters: set[str] = set()  # and consts: not assignable
        self.helper: tuple[str, list[str]] | None = None
        self.fresh = 0

    def pick_var(self, ty: str) -> str | None:
        names = [n for n, t in self.vars.items() if t == ty]
        return self.rng.choice(names) if names else None

    def expr(self, ty: str, depth: int = 0) -> str:
        rng = self.rng
        if rng.random() < self.wrong:
            ty = rng.choice(TYPES)
        leaf = depth > 4 or rng.random() < 0.3
        e = lambda t: self.expr(t, depth + 1)
        if ty == "float":
            if leaf:
                var = self.pick_var("float")
                return rng.choice([rng.choice(self.FLOATS), var or "1.0",
                                   f"{self.pick_var('vec2') or 'vec2(1.0)'}.{rng.choice('xy')}"])
            k = rng.randrange(9)
            if k == 0:
                return f"({e('float')} {rng.choice('+-*/')} {e(rng.choice(['float', 'int']))})"
            if k == 1:
                return f"{rng.choice(self.FLOAT_FNS)}({e('float')})"
            if k == 2:
                fn = rng.choice(["mix", "clamp", "smoothstep"])
                return f"{fn}({e('float')}, {e('float')}, {e('float')})"
            if k == 3:
                fn = rng.choice(["mod", "min", "max", "step", "pow", "atan", "lerp"])
                third = f", {e('float')}" if fn == "lerp" else ""
                return f"{fn}({e('float')}, {e('float')}{third})"
            if k == 4:
                vt = rng.choice(["vec2", "vec3", "vec4"])
                return rng.choice([f"dot({e(vt)}, {e(vt)})", f"length({e(vt)})",
                                   f"distance({e(vt)}, {e(vt)})",
                                   f"{e(vt)}.{rng.choice('xy')}"])
            if k == 5:
                return f"float({e(rng.choice(['int', 'bool', 'float', 'vec3']))})"
            if k == 6:
                return f"({e('bool')} ? {e('float')} : {e(rng.choice(['float', 'int']))})"
            if k == 7 and self.helper:
                name, params = self.helper
                return f"{name}({', '.join(e(p) for p in params)})"
            return f"-({e('float')})"
        if ty == "int":
            if leaf:
                return rng.choice([*self.INTS, self.pick_var("int") or "1"])
            k = rng.randrange(6)
            if k == 0:
                return f"({e('int')} {rng.choice(['+', '-', '*', '/', '%'])} {e('int')})"
            if k == 1:
                return f"int({e(rng.choice(['float', 'float', 'bool', 'int']))})"
            if k == 2:
                fn = rng.choice(["abs", "sign"])
                return f"{fn}({e('int')})"
            if k == 3:
                fn = rng.choice(["min", "max"])
                return f"{fn}({e('int')}, {e('int')})"
            if k == 4:
                return f"clamp({e('int')}, {e('int')}, {e('int')})"
            return f"-({e('int')})"
        if ty == "bool":
            if leaf:
                return rng.choice(["true", "false", self.pick_var("bool") or "true"])
            k = rng.randrange(5)
            if k == 0:
                t = rng.choice(["float", "int"])
                return f"({e(t)} {rng.choice(['<', '<=', '>', '>=', '==', '!='])} {e(t)})"
            if k == 1:
                return f"({e('bool')} {rng.choice(['&&', '||'])} {e('bool')})"
            if k == 2:
                return f"!{e('bool')}"
            if k == 3:
                return f"bool({e(rng.choice(['float', 'int']))})"
            return f"({e('bool')} == {e('bool')})"
        n = int(ty[-1])
        if leaf:
            var = self.pick_var(ty)
            return var or f"{ty}({e('float')})"
        k = rng.randrange(8)
        if k == 0:
            parts, left = [], n
            while left:
                m = rng.randint(1, min(left, 3))
                parts.append(e(T_VEC[m]))
                left -= m
            return f"{ty}({', '.join(parts)})"
        if k == 1:
            other = rng.choice([ty, "float", "int"])
            return f"({e(ty)} {rng.choice('+-*/')} {e(other)})"
        if k == 2:
            return f"{rng.choice(['fract', 'floor', 'abs', 'sin', 'normalize', 'saturate'])}" \
                   f"({e(ty)})"
        if k == 3:
            return f"mix({e(ty)}, {e(ty)}, {e(rng.choice([ty, 'float']))})"
        if k == 4 and n == 3:
            return f"cross({e('vec3')}, {e('vec3')})"
        if k == 5:
            src = rng.choice(["vec2", "vec3", "vec4"])
            sets = rng.choice(["xyzw", "rgba", "stpq"])[: int(src[-1])]
            return f"({e(src)}).{''.join(rng.choice(sets) for _ in range(n))}"
        if k == 6:
            return f"({e('bool')} ? {e(ty)} : {e(ty)})"
        return f"clamp({e(ty)}, {e('float')}, {e('float')})"

    def stmt(self, ret: str, depth: int = 0) -> str:
        rng = self.rng
        k = rng.randrange(10 if depth < 3 else 6)
        if k <= 1:
            ty = rng.choice(TYPES)
            self.fresh += 1
            name = rng.choice(["a", "b", "t", "acc", "kernel", "select", "float16", "global",
                               "true_color", "q"]) + str(self.fresh)
            const = rng.random() < 0.1
            decl = f"{'const ' if const else ''}{ty} {name} = {self.expr(ty)};"
            self.vars[name] = ty
            if const:
                self.counters.add(name)
            return decl
        if k == 2:
            assignable = [n for n in self.vars if n not in self.counters] or ["x"]
            name = rng.choice(assignable)
            ty = self.vars.get(name, "float")
            if T_SIZE.get(ty, 1) > 1 and rng.random() < 0.5:
                n = T_SIZE[ty]
                fields = "".join(rng.sample("xyzw"[:n], rng.randint(1, n)))
                return f"{name}.{fields} {rng.choice(['=', '+=', '*='])} " \
                       f"{self.expr(T_VEC[len(fields)])};"
            op = rng.choice(["=", "=", "+=", "-=", "*=", "/="])
            return f"{name} {op} {self.expr(ty)};"
        if k == 3:
            names = [n for n, t in self.vars.items() if t in ("int", "float", "vec2", "vec3")
                     and n not in self.counters]
            name = rng.choice(names) if names else "x"
            return rng.choice([f"{name}++;", f"--{name};"])
        if k == 4:
            return f"return {self.expr(ret)};"
        if k == 5:
            return ";"
        if k in (6, 7):
            other = f" else {self.block(ret, depth + 1)}" if rng.random() < 0.5 else ""
            return f"if ({self.expr('bool')}) {self.block(ret, depth + 1)}{other}"
        self.fresh += 1
        c = f"i{self.fresh}"
        ty = rng.choice(["int", "int", "float"])
        start = rng.choice(["0", "1", "0", "-2", "N"])
        bound = rng.choice(["3", "4", "2", "0", "5.5", "N", "N + 1", "6", "8", "1"]
                           if rng.random() < 0.95 else ["4095", "4096", "4097", "1e30"])
        cmp = rng.choice(["<", "<", "<=", "!="])
        step = rng.choice([f"{c}++", f"{c} += 1", f"{c} += 2", f"{c}++"])
        if cmp == "!=":
            step = f"{c}++"
        if rng.random() < 0.2:
            start, bound, cmp, step = bound, start, ">", f"{c}--"
        self.vars[c] = ty
        self.counters.add(c)
        body = self.block(ret, depth + 1)
        del self.vars[c]
        self.counters.discard(c)
        return f"for ({ty} {c} = {start}; {c} {cmp} {bound}; {step}) {body}"

    def block(self, ret: str, depth: int) -> str:
        saved = dict(self.vars)
        body = " ".join(self.stmt(ret, depth) for _ in range(self.rng.randint(1, 3)))
        self.vars = saved
        return "{ " + body + " }"

    def program(self) -> str:
        rng = self.rng
        parts = ["const int N = 3;"]
        if rng.random() < 0.5:
            ty = rng.choice(["float", "vec3", "int"])
            self.vars = {"N": "int"}
            parts.append(f"const {ty} K = {self.expr(ty, 3)};")
        if rng.random() < 0.5:
            params = [rng.choice(["float", "vec2", "vec3", "int"])
                      for _ in range(rng.randint(0, 2))]
            ret = rng.choice(["float", "float", "vec3", "int"])
            self.vars = {"N": "int", **{f"p{i}": t for i, t in enumerate(params)}}
            self.counters = {"N"}
            body = " ".join(self.stmt(ret, 1) for _ in range(rng.randint(0, 3)))
            plist = ", ".join(f"{t} p{i}" for i, t in enumerate(params))
            parts.append(f"{ret} helper({plist}) {{ {body} return {self.expr(ret)}; }}")
            self.helper = ("helper", params) if ret == "float" else None
        ret = rng.choice(["float", "vec3"])
        self.vars = {"N": "int", "uv": "vec2", "x": "float", "v": "vec3", "n": "int",
                     "time": "float"}
        self.counters = {"N"}
        if "const float K" in parts[-1] or (len(parts) > 1 and "K =" in parts[1]):
            self.vars["K"] = parts[1].split()[1]
            self.counters.add("K")
        body = " ".join(self.stmt(ret) for _ in range(rng.randint(1, 6)))
        parts.append(f"{ret} shade(vec2 uv, float time) {{ float x = uv.x; "
                     f"vec3 v = vec3(uv, time); int n = int(x * 8.0); {body} "
                     f"return {self.expr(ret)}; }}")
        return "\n".join(parts)


T_VEC = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}
T_SIZE = {"vec2": 2, "vec3": 3, "vec4": 4}


def gen_grammar(rng: random.Random) -> str:
    if rng.random() < 0.8:
        return _Typed(rng).program()
    return _Grammar(rng).program()


STRATEGIES = ("mutate", "tokens", "grammar")


def generate(strategy: str, rng: random.Random, corpus: list[str]) -> str:
    if strategy == "mutate":
        return gen_mutate(rng, corpus)
    if strategy == "tokens":
        return gen_tokens(rng)
    return gen_grammar(rng)


# --- running ----------------------------------------------------------------------------

class CaseTimeout(Exception):
    pass


def _alarm(signum, frame):
    raise CaseTimeout()


def location_problem(err: ShaderError, source: str, filename: str) -> str | None:
    """Why ``err`` is not properly located in ``source`` (None when it is): a ShaderError
    must carry a span inside the file, and its text must show that line and a caret."""
    span = err.span
    if span is None:
        return "no span"
    lines = source.replace("\r\n", "\n").replace("\r", "\n").split("\n")  # GLSL line ends
    if span.filename != filename or not (1 <= span.line <= len(lines)) or span.column < 1:
        return f"span {span} outside the file"
    text = str(err)
    if not text.startswith(f"{span}: {err.kind}: "):
        return "text does not start with file:line:col: kind:"
    line_text = lines[span.line - 1].rstrip("\r")
    if line_text.strip():
        shown = text.split("\n")
        if len(shown) < 3:
            return "no source line / caret"
        if shown[1] != line_text:
            return "wrong source line shown"
    return None


def run_case(source: str, timeout_s: float):
    """(outcome, exception or None, traceback text, number of warnings)."""
    use_alarm = timeout_s > 0 and hasattr(signal, "SIGALRM")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
        try:
            from_source(source, "fuzz.glsl")
            outcome, exc, tb = "accepted", None, ""
        except ShaderError as e:
            outcome, exc, tb = f"ShaderError: {e.kind}", e, ""
            problem = location_problem(e, source, "fuzz.glsl")
            if problem:
                tb = problem
        except CaseTimeout as e:
            outcome, exc, tb = "FAIL: timeout", e, ""
        except Exception as e:  # noqa: BLE001 -- the point is to catch everything else
            outcome, exc, tb = f"FAIL: {type(e).__name__}", e, traceback.format_exc()
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
    return outcome, exc, tb, len(caught)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=str(ROOT / "out" / "bench" / "fuzz.json"))
    ap.add_argument("--case-timeout", type=float, default=10.0,
                    help="seconds before a case counts as a timeout failure (0: none)")
    ap.add_argument("--show", type=int, default=5, help="failures to print in full")
    args = ap.parse_args(argv)

    if hasattr(signal, "SIGALRM"):
        signal.signal(signal.SIGALRM, _alarm)
    rng = random.Random(args.seed)
    corpus = shader_corpus()
    table: dict[str, collections.Counter] = {s: collections.Counter() for s in STRATEGIES}
    failures, warned, kinds_seen = [], 0, collections.Counter()
    badly_located, located_kinds = [], collections.Counter()
    t0 = time.perf_counter()
    slowest = (0.0, "")
    for case in range(args.cases):
        strategy = STRATEGIES[case % len(STRATEGIES)]
        source = generate(strategy, rng, corpus)
        c0 = time.perf_counter()
        outcome, exc, tb, nwarn = run_case(source, args.case_timeout)
        dt = time.perf_counter() - c0
        if dt > slowest[0]:
            slowest = (dt, source)
        table[strategy][outcome] += 1
        warned += nwarn > 0
        if outcome.startswith("ShaderError") and tb:
            located_kinds[tb] += 1
            badly_located.append({"case": case, "strategy": strategy, "problem": tb,
                                  "message": str(exc)[:500], "source": source[:1000]})
        if outcome.startswith("FAIL"):
            failures.append({"case": case, "strategy": strategy, "outcome": outcome,
                             "message": str(exc)[:500], "source": source[:2000],
                             "traceback": tb[-4000:]})
            kinds_seen[outcome] += 1
    elapsed = time.perf_counter() - t0

    outcomes = sorted({o for c in table.values() for o in c},
                      key=lambda o: (o.startswith("FAIL"), o != "accepted", o))
    width = max([len(o) for o in outcomes] + [7])
    print(f"clbl front-end fuzz: {args.cases} cases, seed {args.seed}, {elapsed:.1f} s "
          f"({1e3 * elapsed / max(args.cases, 1):.2f} ms/case)")
    header = f"{'outcome':<{width}} " + " ".join(f"{s:>8}" for s in STRATEGIES) + f" {'total':>8}"
    print(header)
    print("-" * len(header))
    totals = collections.Counter()
    for o in outcomes:
        row = [table[s][o] for s in STRATEGIES]
        totals[o] = sum(row)
        print(f"{o:<{width}} " + " ".join(f"{n:>8}" for n in row) + f" {sum(row):>8}")
    print("-" * len(header))
    print(f"{'total':<{width}} " + " ".join(f"{sum(table[s].values()):>8}" for s in STRATEGIES)
          + f" {args.cases:>8}")
    print(f"cases that raised Python warnings: {warned}")
    print(f"slowest case: {slowest[0]:.3f} s")
    print(f"ShaderErrors not properly located: {len(badly_located)}"
          + (f" ({', '.join(f'{k}: {n}' for k, n in located_kinds.most_common())})"
             if badly_located else ""))
    for b in badly_located[:2]:
        print(f"  e.g. case {b['case']}: {b['problem']}: {b['source'][:80]!r}")
    print(f"non-ShaderError failures: {len(failures)}")
    for f in failures[: args.show]:
        print(f"\n--- case {f['case']} ({f['strategy']}): {f['outcome']}: {f['message'][:200]}")
        print("source:\n" + f["source"][:600])
        tb_lines = f["traceback"].rstrip().split("\n")
        if len(tb_lines) > 14:
            tb_lines = tb_lines[:3] + ["  ..."] + tb_lines[-10:]
        print("\n".join(tb_lines))

    report = {
        "cases": args.cases, "seed": args.seed, "elapsed_s": round(elapsed, 3),
        "by_strategy": {s: dict(table[s]) for s in STRATEGIES}, "totals": dict(totals),
        "accepted": totals["accepted"],
        "shader_errors": {o.split(": ", 1)[1]: n for o, n in totals.items()
                          if o.startswith("ShaderError")},
        "non_shader_errors": len(failures), "failure_kinds": dict(kinds_seen),
        "cases_with_warnings": warned, "slowest_case_s": round(slowest[0], 4),
        "slowest_case_source": slowest[1][:4000],
        "badly_located_shader_errors": len(badly_located),
        "badly_located_kinds": dict(located_kinds),
        "badly_located_examples": badly_located[:20],
        "failures": failures[:50],
    }
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=2))
    print(f"wrote {path}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
