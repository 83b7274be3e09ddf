"""Property tests: the front end (parse + type check + elaborate, i.e. ``from_source``)
raises nothing but :class:`ShaderError`, and every ShaderError it raises is located.

Inputs: (a) valid shaders (``shaders/*.glsl`` plus inline ones) mutated at character,
token and line level; (b) random streams of the language's tokens and junk; (c) random
programs shaped like the grammar, with random types and extreme literals, so the type
checker and the elaborator (constant folding, unrolling) see many well-formed inputs;
(d) deep nesting (fixed depths).  Any exception other than ShaderError propagates and
fails the test.

``bench/fuzz.py`` runs the same kinds of input, seeded and without hypothesis, at scale.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clbl.lang import ShaderError
from clbl.shader import from_source

ROOT = Path(__file__).resolve().parents[1]
FILENAME = "fuzz.glsl"

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy folding inf/nan

FUZZ = settings(max_examples=300, deadline=None, derandomize=False,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much])

INLINE = [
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
    int big = 2147483647;
    int q = -7 / 2 + 7 % 3 + big / 1000000 + int(3.5e2);
    return r + float(q) * 0.0;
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
]
CORPUS = [p.read_text() for p in sorted((ROOT / "shaders").glob("*.glsl"))] + INLINE

TYPES = ["float", "int", "bool", "vec2", "vec3", "vec4"]
KEYWORDS = ["const", "in", "void", "true", "false", "if", "else", "for", "return"] + TYPES
UNSUPPORTED = ["while", "do", "break", "continue", "switch", "case", "discard", "struct",
               "uniform", "out", "inout", "sampler2D", "double", "uint", "precision", "layout",
               "mat3", "ivec2", "texture", "dFdx", "gl_FragCoord", "a__b"]
NAMES = ["uv", "position", "normal", "light_dir", "view_dir", "time", "shade", "x", "i", "k",
         "c", "f", "N", "sin", "floor", "fract", "frac", "lerp", "saturate", "mix", "step",
         "dot", "cross", "length", "clamp", "min", "max", "abs", "mod", "pow", "atan",
         "kernel", "select", "float16"]
FIELDS = ["x", "y", "z", "w", "xy", "yx", "xyz", "rgb", "rgba", "st", "xx", "xq", "xyzw",
          "xxxxx", "s", "bgr", "xg"]
NUMBERS = ["0", "1", "2", "7", "0.0", "1.0", "0.5", ".5", "2.", "1e3", "1e30", "1e38", "1e39",
           "3.4e38", "1e-45", "1.0f", "0x10", "0xFFFFFFFF", "1u", "2147483647", "2147483648",
           "99999999999999999999", "4097", "08", "1e", "0x"]
OPERATORS = ["+", "-", "*", "/", "%", "=", "+=", "-=", "*=", "/=", "++", "--", "==", "!=",
             "<", "<=", ">", ">=", "&&", "||", "!", "?", ":"]
PUNCT = ["(", ")", "{", "}", ";", ",", "."]
JUNK = ["@", "`", "#", "#version 330", "[", "]", "[0]", "^", "&", "|", "~", '"', "'", "$",
        "\\", "é", "\x00", "\t", "\r", "\f", "/*", "*/", "//", "\n", "/* c */", "\x0b"]
VOCAB = KEYWORDS + UNSUPPORTED + NAMES + NUMBERS + OPERATORS + PUNCT
ALL_TOKENS = VOCAB + JUNK

TOKEN_RE = re.compile(r"\s+|//[^\n]*|/\*|\*/|[A-Za-z_]\w*|(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
                      r"[fFuU]?|\+\+|--|&&|\|\||[-+*/=!<>]=|.", re.DOTALL)
NUMBER_RE = re.compile(r"^(?:\d+\.?\d*|\.\d+)")


def tokenize(source: str) -> list[str]:
    return TOKEN_RE.findall(source)


def front_end(source: str) -> None:
    """Run parse + check + elaborate; a ShaderError must be located, anything else escapes."""
    try:
        from_source(source, FILENAME)
    except ShaderError as err:
        check_located(err, source)


def check_located(err: ShaderError, source: str) -> None:
    span = err.span
    assert span is not None, f"ShaderError without a location: {err!r}"
    assert span.filename == FILENAME
    # GLSL ends lines at LF, CRLF or a lone CR; the parser normalises to LF.
    lines = source.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    assert 1 <= span.line <= len(lines), (span, str(err))
    assert span.column >= 1, (span, str(err))
    text = str(err)
    assert text.startswith(f"{FILENAME}:{span.line}:{span.column}: {err.kind}: "), text
    line_text = lines[span.line - 1].rstrip("\r")
    if line_text.strip():
        shown = text.split("\n")
        assert len(shown) >= 3, f"no source line / caret for {span}: {text!r}"
        assert shown[1] == line_text, f"wrong source line shown for {span}: {text!r}"
        assert re.fullmatch(r"[ \t]*\^~*", shown[2]), text


# --- (a) mutations of valid shaders ---------------------------------------------------------

CHARS = st.one_of(st.sampled_from(list("abxyz_019 .;,(){}+-*/%=<>!&|?:#@`[]^~\"'\\\n\t")),
                  st.characters(codec="utf-8"),
                  st.sampled_from(["\x00", "é", "\r", "\x0b", "\f", "\ufeff"]))


def _index(draw, n: int) -> int:
    return draw(st.integers(0, max(n - 1, 0)))


@st.composite
def mutated(draw) -> str:
    src = draw(st.sampled_from(CORPUS))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["del-char", "ins-char", "dup-span", "swap-chars",
                                   "del-token", "ins-token", "dup-tokens", "swap-tokens",
                                   "replace-token", "extreme-number", "rename", "splice"]))
        if op.endswith(("char", "chars")) or op == "dup-span":
            s = list(src)
            i = _index(draw, len(s))
            if op == "del-char" and s:
                del s[i]
            elif op == "ins-char":
                s.insert(i, draw(CHARS))
            elif op == "dup-span":
                j = i + draw(st.integers(1, 12))
                s[i:i] = s[i:j]
            elif op == "swap-chars" and len(s) > 1:
                j = _index(draw, len(s))
                s[i], s[j] = s[j], s[i]
            src = "".join(s)
        elif op == "splice":
            lines = src.split("\n")
            other = draw(st.sampled_from(CORPUS)).split("\n")
            k = _index(draw, len(other))
            piece = other[k:k + draw(st.integers(1, 4))]
            i = draw(st.integers(0, len(lines)))
            if draw(st.booleans()):
                lines[i:i + len(piece)] = piece
            else:
                lines[i:i] = piece
            src = "\n".join(lines)
        else:
            toks = tokenize(src)
            solid = [k for k, t in enumerate(toks) if not t.isspace()] or [0]
            i = draw(st.sampled_from(solid))
            if op == "del-token" and toks:
                del toks[i]
            elif op == "ins-token":
                toks.insert(i, draw(st.sampled_from(["", " "])) + draw(st.sampled_from(ALL_TOKENS))
                            + " ")
            elif op == "dup-tokens" and toks:
                toks[i:i] = toks[i:i + draw(st.integers(1, 8))]
            elif op == "swap-tokens" and toks:
                j = draw(st.sampled_from(solid))
                toks[i], toks[j] = toks[j], toks[i]
            elif op == "replace-token" and toks:
                toks[i] = draw(st.sampled_from(ALL_TOKENS))
            elif op == "extreme-number":
                nums = [k for k, t in enumerate(toks) if NUMBER_RE.match(t)]
                if nums:
                    toks[draw(st.sampled_from(nums))] = draw(st.sampled_from(NUMBERS))
            elif op == "rename":
                names = [k for k, t in enumerate(toks) if re.match(r"[A-Za-z_]", t)]
                if names:
                    toks[draw(st.sampled_from(names))] = draw(
                        st.sampled_from(NAMES + KEYWORDS + UNSUPPORTED))
            src = "".join(toks)
    return src


@FUZZ
@given(mutated())
def test_mutated_shaders_raise_only_shader_errors(source):
    front_end(source)


def test_corpus_is_valid():
    for source in CORPUS:
        from_source(source, FILENAME)


# --- (b) random token streams --------------------------------------------------------------

@st.composite
def token_streams(draw) -> str:
    pool = draw(st.sampled_from([ALL_TOKENS, VOCAB, KEYWORDS + NAMES + OPERATORS + PUNCT]))
    toks = draw(st.lists(st.tuples(st.sampled_from(pool), st.sampled_from([" ", "", "\n"])),
                         max_size=40))
    text = "".join(t + sep for t, sep in toks)
    wrap = draw(st.sampled_from(["bare", "body", "expr", "global"]))
    if wrap == "body":
        return "float shade(vec2 uv) {\n" + text + "\nreturn 0.0;\n}\n"
    if wrap == "expr":
        return "float shade(vec2 uv) {\nreturn " + text + ";\n}\n"
    if wrap == "global":
        return text + "\nfloat shade(vec2 uv) { return 0.0; }\n"
    return text


@FUZZ
@given(token_streams())
def test_token_streams_raise_only_shader_errors(source):
    front_end(source)


# --- (c) random programs shaped like the grammar ------------------------------------------------

class Chooser:
    """random.Random-like choices backed by hypothesis draws (so failures shrink)."""

    def __init__(self, draw):
        self.draw = draw

    def choice(self, items):
        return self.draw(st.sampled_from(list(items)))

    def below(self, n: int) -> int:
        return self.draw(st.integers(0, n - 1))

    def chance(self, percent: int) -> bool:
        return self.draw(st.integers(0, 99)) < percent


VEC = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}
SIZE = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}
FLOAT_LEAVES = ["1.0", "0.0", "0.5", "1e30", "1e38", "3.4e38", "1e39", "1e-45", "2.", ".25",
                "1.0f"]
INT_LEAVES = ["1", "0", "2", "7", "2147483647", "0x7FFFFFFF", "16"]
FN1 = ["sin", "floor", "fract", "frac", "abs", "saturate", "sqrt", "exp", "log", "sign", "ceil",
       "trunc", "asin", "acos", "atan", "exp2", "log2", "inversesqrt", "radians", "degrees"]


class TypedProgram:
    """Programs that mostly type-check, so the elaborator runs: every expression is built for
    a wanted type, with a small chance of a wrong one.  Depth-bounded."""

    def __init__(self, c: Chooser):
        self.c = c
        self.vars: dict[str, str] = {}
        self.fixed: set[str] = set()  # consts and loop counters
        self.fresh = 0

    def var(self, ty):
        names = [n for n, t in self.vars.items() if t == ty]
        return self.c.choice(names) if names else None

    def expr(self, ty: str, depth: int = 0) -> str:
        c = self.c
        if c.chance(2):
            ty = c.choice(TYPES)
        e = lambda t: self.expr(t, depth + 1)
        leaf = depth >= 4 or c.chance(35)
        if ty == "float":
            if leaf:
                swizzles = [f"{n}.{c.choice('xy')}" for n, t in self.vars.items() if t != "float"
                            and t in SIZE]
                return c.choice(FLOAT_LEAVES + [n for n, t in self.vars.items() if t == "float"]
                                + swizzles[:1])
            k = c.below(8)
            if k == 0:
                return f"({e('float')} {c.choice('+-*/')} {e(c.choice(['float', 'int']))})"
            if k == 1:
                return f"{c.choice(FN1)}({e('float')})"
            if k == 2:
                fn = c.choice(["mix", "clamp", "smoothstep", "lerp"])
                return f"{fn}({e('float')}, {e('float')}, {e('float')})"
            if k == 3:
                fn = c.choice(["mod", "min", "max", "step", "pow", "atan"])
                return f"{fn}({e('float')}, {e('float')})"
            if k == 4:
                vt = c.choice(["vec2", "vec3", "vec4"])
                return c.choice([f"dot({e(vt)}, {e(vt)})", f"length({e(vt)})",
                                 f"distance({e(vt)}, {e(vt)})", f"({e(vt)}).{c.choice('xyrs')}"])
            if k == 5:
                return f"float({e(c.choice(['int', 'bool', 'float', 'vec3']))})"
            if k == 6:
                return f"({e('bool')} ? {e('float')} : {e(c.choice(['float', 'int']))})"
            return f"-({e('float')})"
        if ty == "int":
            if leaf:
                return c.choice(INT_LEAVES + [n for n, t in self.vars.items() if t == "int"])
            k = c.below(6)
            if k == 0:
                return f"({e('int')} {c.choice(['+', '-', '*', '/', '%'])} {e('int')})"
            if k == 1:
                return f"int({e(c.choice(['float', 'float', 'bool', 'int']))})"
            if k == 2:
                return f"{c.choice(['abs', 'sign'])}({e('int')})"
            if k == 3:
                return f"{c.choice(['min', 'max'])}({e('int')}, {e('int')})"
            if k == 4:
                return f"clamp({e('int')}, {e('int')}, {e('int')})"
            return f"-({e('int')})"
        if ty == "bool":
            if leaf:
                return c.choice(["true", "false", self.var("bool") or "true"])
            k = c.below(4)
            if k == 0:
                t = c.choice(["float", "int"])
                return f"({e(t)} {c.choice(['<', '<=', '>', '>=', '==', '!='])} {e(t)})"
            if k == 1:
                return f"({e('bool')} {c.choice(['&&', '||'])} {e('bool')})"
            if k == 2:
                return f"!({e('bool')})"
            return f"bool({e(c.choice(['float', 'int']))})"
        n = SIZE[ty]
        if leaf:
            return self.var(ty) or f"{ty}({e('float')})"
        k = c.below(7)
        if k == 0:
            parts, left = [], n
            while left:
                m = c.choice(range(1, min(left, 3) + 1))
                parts.append(e(VEC[m]))
                left -= m
            return f"{ty}({', '.join(parts)})"
        if k == 1:
            return f"({e(ty)} {c.choice('+-*/')} {e(c.choice([ty, 'float', 'int']))})"
        if k == 2:
            return f"{c.choice(['fract', 'floor', 'abs', 'sin', 'normalize', 'saturate'])}({e(ty)})"
        if k == 3:
            return f"mix({e(ty)}, {e(ty)}, {e(c.choice([ty, 'float']))})"
        if k == 4 and n == 3:
            return f"cross({e('vec3')}, {e('vec3')})"
        if k == 5:
            src = c.choice(["vec2", "vec3", "vec4"])
            letters = c.choice(["xyzw", "rgba", "stpq"])[:SIZE[src]]
            return f"({e(src)}).{''.join(c.choice(letters) for _ in range(n))}"
        return f"({e('bool')} ? {e(ty)} : {e(ty)})"

    def stmt(self, ret: str, depth: int = 0) -> str:
        c = self.c
        k = c.below(9 if depth < 2 else 5)
        if k <= 1:
            ty = c.choice(TYPES)
            self.fresh += 1
            name = c.choice(["a", "t", "kernel", "select", "float16"]) + str(self.fresh)
            const = c.chance(10)
            text = f"{'const ' if const else ''}{ty} {name} = {self.expr(ty)};"
            self.vars[name] = ty
            if const:
                self.fixed.add(name)
            return text
        if k == 2:
            names = [n for n in self.vars if n not in self.fixed] or ["x"]
            name = c.choice(names)
            ty = self.vars.get(name, "float")
            if SIZE.get(ty, 1) > 1 and c.chance(50):
                letters = "xyzw"[:SIZE[ty]]
                fields = "".join(dict.fromkeys(c.choice(letters) for _ in range(c.below(3) + 1)))
                value = self.expr(VEC[len(fields)])
                return f"{name}.{fields} {c.choice(['=', '+=', '*='])} {value};"
            return f"{name} {c.choice(['=', '+=', '-=', '*=', '/='])} {self.expr(ty)};"
        if k == 3:
            return f"return {self.expr(ret)};"
        if k == 4:
            names = [n for n, t in self.vars.items() if t in ("int", "float", "vec2")
                     and n not in self.fixed] or ["x"]
            return f"{c.choice(names)}{c.choice(['++', '--'])};"
        if k in (5, 6):
            other = f" else {self.block(ret, depth + 1)}" if c.chance(50) else ""
            return f"if ({self.expr('bool')}) {self.block(ret, depth + 1)}{other}"
        self.fresh += 1
        i = f"i{self.fresh}"
        ty = c.choice(["int", "float"])
        start = c.choice(["0", "1", "-2", "N"])
        bound = c.choice(["3", "4", "0", "5.5", "N", "N + 1"] if not c.chance(8)
                         else ["4097", "1e30", "2147483647", "x"])
        cmp = c.choice(["<", "<=", "!="])
        step = c.choice([f"{i}++", f"{i} += 2"] + ([f"{i} += 0.5"] if ty == "float" else []))
        if cmp == "!=":
            ty, step, bound = "int", f"{i}++", c.choice(["3", "N", "N + 1"])
        self.vars[i] = ty
        self.fixed.add(i)
        body = self.block(ret, depth + 1)
        del self.vars[i]
        return f"for ({ty} {i} = {start}; {i} {cmp} {bound}; {step}) {body}"

    def block(self, ret: str, depth: int) -> str:
        saved = dict(self.vars)
        text = " ".join(self.stmt(ret, depth) for _ in range(self.c.below(3) + 1))
        self.vars = saved
        return "{ " + text + " }"

    def program(self) -> str:
        c = self.c
        parts = ["const int N = 3;", "const float K = 0.5;"]
        self.vars, self.fixed = {"N": "int", "K": "float"}, {"N", "K"}
        if c.chance(40):
            ty = c.choice(["float", "int", "vec3"])
            parts.append(f"const {ty} G = {self.expr(ty, 2)};")
            self.vars["G"] = ty
            self.fixed.add("G")
        base = dict(self.vars)
        calls = ""
        if c.chance(40):
            ret = c.choice(["float", "vec3", "int"])
            self.vars = {**base, "p": "float", "q": "vec3"}
            inner = " ".join(self.stmt(ret, 1) for _ in range(c.below(3)))
            parts.append(f"{ret} helper(float p, vec3 q) {{ {inner} return {self.expr(ret)}; }}")
            calls = {"float": " x += helper(x, v);", "vec3": " v = helper(x, v);",
                     "int": " n = helper(x, v);"}[ret]
        ret = c.choice(["float", "vec3"])
        self.vars = {**base, "uv": "vec2", "time": "float", "x": "float", "v": "vec3", "n": "int"}
        body = " ".join(self.stmt(ret) for _ in range(c.below(5) + 1))
        parts.append(f"{ret} shade(vec2 uv, float time) {{ float x = uv.x; vec3 v = vec3(uv, time);"
                     f" int n = int(x * 8.0);{calls} {body} return {self.expr(ret)}; }}")
        return "\n".join(parts)


@st.composite
def programs(draw) -> str:
    return TypedProgram(Chooser(draw)).program()


@FUZZ
@given(programs())
def test_random_programs_raise_only_shader_errors(source):
    front_end(source)


# --- (d) deep nesting ------------------------------------------------------------------------

NESTINGS = {
    "parens": lambda n: "return " + "(" * n + "uv.x" + ")" * n + ";",
    "sum": lambda n: "return " + " + ".join(["uv.x"] * (n + 1)) + ";",
    "unary": lambda n: "return " + "-" * n + "uv.x;",
    "calls": lambda n: "return " + "sin(" * n + "uv.x" + ")" * n + ";",
    "blocks": lambda n: "{" * n + "}" * n + " return 0.0;",
    "ifs": lambda n: "if (uv.x > 0.0) " * n + "return 1.0; return 0.0;",
    "ternaries": lambda n: "return " + "uv.x > 0.5 ? 1.0 : " * n + "0.0;",
    "swizzles": lambda n: "return uv" + ".xy" * n + ".x;",
}


# Fixed depths rather than drawn ones: whether a RecursionError happens depends on the
# interpreter's stack, so shrinking towards the threshold would only report flakiness.
@pytest.mark.parametrize("depth", [1, 50, 300, 1000, 3000])
@pytest.mark.parametrize("shape", sorted(NESTINGS))
def test_deep_nesting_raises_only_shader_errors(shape, depth):
    front_end("float shade(vec2 uv)\n{\n    " + NESTINGS[shape](depth) + "\n}\n")
