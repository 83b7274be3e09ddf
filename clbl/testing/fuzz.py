"""Fuzz inputs for the shader front end (parse + type check + elaborate) and their check.

The front end's contract is that it raises nothing but :class:`ShaderError`, and that
every ShaderError is located (a span inside the file, and a text showing that line
under a caret).  ``bench/fuzz.py`` checks it on thousands of seeded cases and
``tests/test_fuzz.py`` with hypothesis; both draw their inputs from here:

* ``mutate``  -- valid shaders (a corpus) with characters or tokens deleted, inserted,
  duplicated, swapped or replaced, lines spliced in from other shaders, and keywords,
  operators and extreme literals inserted;
* ``tokens``  -- random streams of the language's tokens and some junk, bare, at the top
  level before a valid entry function, or inside one;
* ``grammar`` -- random programs shaped like the grammar (:mod:`clbl.testing.programs`)
  that reach the type checker and the elaborator.

Every generator is a pure function of ``rng``, an object with the :class:`Rng` subset of
:class:`random.Random`'s methods: the bench passes ``random.Random(seed)``, so a run is
reproducible from its seed alone, and the tests pass hypothesis's
``randoms(use_true_random=False)``, whose answers are draws that shrink.  Chances are
whole percents (:func:`chance`).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Protocol, TypeVar

from clbl.lang import ShaderError
from clbl.shader import from_source
from clbl.source.errors import shown as shown_text

T = TypeVar("T")


class Rng(Protocol):
    """The part of :class:`random.Random` the generators use (hypothesis's randoms too)."""

    def choice(self, seq: Sequence[T]) -> T: ...
    def randrange(self, start: int, stop: int | None = None) -> int: ...
    def randint(self, a: int, b: int) -> int: ...
    def sample(self, population: Sequence[T], k: int) -> list[T]: ...


def chance(rng: Rng, percent: int) -> bool:
    """True ``percent`` times in a hundred.

    Hypothesis shrinks a draw towards 0 and answers 0 several times too often, so a chance
    shrinks towards True and fires a little too often: callers phrase it so that True is
    the simpler outcome (a leaf, a well-typed node, no optional part), and a rare
    complication as ``not chance(rng, 98)``.  (Not ``rng.random() < p``: hypothesis's
    floats crowd near 0, and a 2% chance would fire several times too often.)"""
    return rng.randrange(100) < percent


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
    # a loop long enough to stay a loop (clbl.ir.loops), with continue, break and struct state
    """
struct Orbit { vec2 z; float n; };
float shade(vec2 uv)
{
    Orbit o = Orbit(vec2(0.0), 0.0);
    vec2 c = uv * 0.25 - vec2(1.5, 1.0);
    for (int i = 0; i < 100; i++) {
        if (i % 9 == 4) continue;
        o.z = vec2(o.z.x * o.z.x - o.z.y * o.z.y, 2.0 * o.z.x * o.z.y) + c;
        if (dot(o.z, o.z) > 16.0) break;
        o.n += 1.0;
    }
    return o.n / 100.0 + 0.1 * fract(o.z.x);
}
""",
    # integer edge cases: INT_MAX, negative division and modulo, a float-to-int cast
    """
float shade(vec2 uv)
{
    float ss = fract(10.0 * uv.s) - 0.5;
    float tt = fract(10.0 * uv.t) - 0.5;
    int big = 2147483647;
    int q = -7 / 2 + 7 % 3 + big / 1000000 + int(3.5e2);
    float m = min(ss, tt) + max(1, 2) + float(q) * 0.0;
    return step(ss * ss + tt * tt, 0.2) + 0.0 * m;
}
""",
]


# shaders as people write them: each convention, the preprocessor, uniforms, out parameters
INLINE_SHADERS += [
    """#define CELLS 6.0
#define R(t) (0.3 + 0.1 * sin(t))
#if defined(GL_ES) && __VERSION__ >= 300
#define HQ 1
#endif
void disc(vec2 g, out float d) { d = length(g); }
void mainImage(out vec4 fragColor, in vec2 fragCoord)
{
    vec2 uv = (2.0 * fragCoord - iResolution.xy) / iResolution.y;
    vec2 g = fract(uv * CELLS) - 0.5;
    float d;
    disc(g, d);
    fragColor = vec4(vec3(step(d, R(iTime))), 1.0);
}
""",
    """#ifdef GL_ES
precision mediump float;
#endif
uniform vec2 u_resolution;
uniform float u_time;
float total = 0.0;
void add(float v) { total += v; }
void main() {
    vec2 st = gl_FragCoord.xy / u_resolution.xy;
    add(step(0.5, fract(st.x * 8.0 + u_time)));
    add(0.5 * step(0.5, fract(st.y * 8.0)));
    gl_FragColor = vec4(vec3(total / 1.5), 1.0);
}
""",
    """shader_type canvas_item;
render_mode unshaded;
uniform vec4 tint : source_color = vec4(1.0, 0.5, 0.2, 1.0);
uniform float scale : hint_range(1.0, 32.0, 0.5) = 8.0;
void fragment() {
    float s = step(0.5, fract(UV.x * scale + TIME));
    COLOR = vec4(tint.rgb * s, 1.0);
}
""",
    """uniform float time;
uniform vec3 color = vec3(0.2, 0.6, 1.0);
varying vec2 vUv;
void main() {
    float v = sin(vUv.x * 40.0 + time) + sin(vUv.y * 30.0);
    gl_FragColor = vec4(color * (0.5 + 0.25 * v), 1.0);
}
""",
]


def shader_corpus(shader_dir: Path | None = None) -> list[str]:
    """The ``*.glsl`` files of ``shader_dir`` (when given and present) plus the inline ones.

    The directory is the caller's: an installed package ships no ``shaders/``."""
    files = sorted(shader_dir.glob("*.glsl")) if shader_dir and shader_dir.is_dir() else []
    return [f.read_text() for f in files] + INLINE_SHADERS


# --- vocabulary ---------------------------------------------------------------------------

TYPES = ["float", "int", "bool", "vec2", "vec3", "vec4", "mat2", "mat3", "uint", "ivec2"]
KEYWORDS = ["const", "in", "void", "true", "false", "if", "else", "for", "return", "break",
            "continue", "while", "do", "switch", "case", "default", "struct"] + TYPES
UNSUPPORTED = ["discard",
               "uniform", "out", "inout", "sampler2D", "double", "uint", "precision", "highp",
               "layout", "mat2x3", "dvec2", "bvec4", "texture", "dFdx", "gl_FragCoord", "a__b"]
BUILTIN_NAMES = ["sin", "cos", "floor", "fract", "frac", "lerp", "saturate", "mix", "step",
                 "smoothstep", "dot", "cross", "length", "normalize", "clamp", "min", "max",
                 "abs", "mod", "pow", "atan"]
# Legal shader identifiers that are OpenCL C words, or start like keywords: the lowering
# must rename them, the lexer must not split them.
TRICKY_NAMES = ["kernel", "select", "float16", "global", "true_color", "constant", "incase"]
NAMES = (["uv", "position", "normal", "light_dir", "view_dir", "time", "shade", "x", "y", "i",
          "j", "k", "c", "f", "g", "N", "SCALE"] + BUILTIN_NAMES + TRICKY_NAMES)
FIELDS = ["x", "y", "z", "w", "xy", "yx", "xyz", "rgb", "rgba", "st", "xx", "xq", "zw",
          "xyzw", "xxxxx", "s", "q", "bgr", "xg"]
# Literals the lexer accepts, many at or past the limits of int and float ...
LITERALS = ["0", "1", "2", "3", "7", "0.0", "1.0", "0.5", ".5", "2.", "1e3", "1e30", "1e38",
            "1e39", "3.4e38", "1e-45", "1.0f", "0x10", "0xFFFFFFFF", "0x7FFFFFFF", "1u",
            "2147483647", "2147483648", "4294967296", "99999999999999999999", "4096", "4097"]
# ... and number-like text it must reject.
NUMBERS = LITERALS + ["08", "1e", "0x"]
ARITH_OPS = ["+", "-", "*", "/", "%"]
ASSIGN_OPS = ["=", "+=", "-=", "*=", "/="]
COMPARE_OPS = ["==", "!=", "<", "<=", ">", ">="]
LOGIC_OPS = ["&&", "||"]
OPERATORS = ARITH_OPS + ASSIGN_OPS + ["++", "--"] + COMPARE_OPS + LOGIC_OPS + ["!", "?", ":"]
PUNCT = ["(", ")", "{", "}", ";", ",", "."]
JUNK = ["@", "`", "#", "#version 330", "[", "]", "[0]", "^", "&", "|", "~", '"', "'", "$",
        "\\", "é", "\x00", "\t", "\r", "\f", "/*", "*/", "//", "\n", "/* c */", "\u2028",
        "\x0b",
        # the preprocessor and the conventions
        "\n#define A 1.0\n", "\n#define F(x) (x * 2.0)\n", "\n#if A\n", "\n#ifdef GL_ES\n",
        "\n#else\n", "\n#endif\n", "\n#undef A\n", "\n#include \"x.glsl\"\n", "\n#error e\n",
        "\n#version 300 es\n", "##", "__LINE__", "F(", "A", "mainImage", "iTime",
        "iResolution", "gl_FragCoord", "gl_FragColor", "fragCoord", "void main()",
        "shader_type canvas_item;", "render_mode unshaded;", "COLOR", "UV", "TIME",
        ": hint_range(0.0, 1.0)", ": source_color", "varying vec2 vUv;", "uniform float u;",
        "out vec4 o;", "inout", "precision mediump float;", "texture(iChannel0, uv)"]
VOCAB = KEYWORDS + UNSUPPORTED + NAMES + NUMBERS + OPERATORS + PUNCT
ALL_TOKENS = VOCAB + JUNK
TOKEN_POOLS = [ALL_TOKENS, VOCAB, KEYWORDS + NAMES + OPERATORS + PUNCT]

TOKEN_RE = re.compile(r"\s+|//[^\n]*|/\*|\*/|[A-Za-z_]\w*|(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
                      r"[fFuU]?|\+\+|--|&&|\|\||[-+*/=!<>]=|.", re.DOTALL)
NUMBER_RE = re.compile(r"(?:\d+\.?\d*|\.\d+)")
NAME_RE = re.compile(r"[A-Za-z_]")


def tokenize(source: str) -> list[str]:
    """Split source into tokens, whitespace kept, so ``"".join`` gives it back."""
    return TOKEN_RE.findall(source)


# --- mutations of valid shaders -----------------------------------------------------------

SOURCE_CHARS = "abcxyz_019 .;,(){}+-*/%=<>!&|?:#@`[]^~\"'\\\n\t"
# Characters that are line ends, spaces or letters to some tools and not to others.
ODD_CHARS = ["\x00", "é", "\u2028", "\r", "\x0b", "\f", "\ufeff", "𝑥"]


def random_char(rng: Rng) -> str:
    r = rng.randrange(100)
    if r < 60:
        return rng.choice(SOURCE_CHARS)
    if r < 80:
        return chr(rng.randrange(32, 127))
    if r < 95:
        return rng.choice(ODD_CHARS)
    code = rng.randrange(0x80, 0x110000)
    return chr(code) if not 0xD800 <= code < 0xE000 else "\ufffd"  # no lone surrogates


def _edit(items: list, rng: Rng, positions: list[int], fresh: Callable[[], str],
          longest_run: int) -> None:
    """One edit in place: delete, insert ``fresh()``, duplicate a run, swap two, replace.

    Only ``positions`` are edited (for tokens: not whitespace, so an edit shows)."""
    op = rng.randrange(5)
    if not positions:
        if op == 1:
            items.insert(0, fresh())
        return
    i = rng.choice(positions)
    if op == 0:
        del items[i]
    elif op == 1:
        items.insert(i, fresh())
    elif op == 2:
        items[i:i] = items[i:i + rng.randint(1, longest_run)]
    elif op == 3:
        j = rng.choice(positions)
        items[i], items[j] = items[j], items[i]
    else:
        items[i] = fresh()


def mutate_chars(src: str, rng: Rng) -> str:
    s = list(src)
    for _ in range(rng.randint(1, 4)):
        _edit(s, rng, list(range(len(s))), lambda: random_char(rng), 12)
    return "".join(s)


def _spaced_token(rng: Rng) -> str:
    return rng.choice(["", " "]) + rng.choice(ALL_TOKENS) + " "


def mutate_tokens(src: str, rng: Rng) -> str:
    toks = tokenize(src)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(7)
        if op < 5:
            solid = [k for k, t in enumerate(toks) if not t.isspace()]
            _edit(toks, rng, solid, lambda: _spaced_token(rng), 8)
            continue
        # replace a number with an extreme literal, or a name with another name or keyword
        pattern, pool = ((NUMBER_RE, NUMBERS) if op == 5
                         else (NAME_RE, NAMES + KEYWORDS + UNSUPPORTED))
        hits = [k for k, t in enumerate(toks) if pattern.match(t)]
        if hits:
            toks[rng.choice(hits)] = rng.choice(pool)
    return "".join(toks)


def splice_lines(src: str, rng: Rng, corpus: Sequence[str]) -> str:
    lines = src.split("\n")
    other = rng.choice(corpus).split("\n")
    piece = other[rng.randrange(len(other)):][: rng.randint(1, 4)]
    i = rng.randrange(len(lines) + 1)
    if chance(rng, 50) and i < len(lines):
        lines[i:i + len(piece)] = piece  # overwrite
    else:
        lines[i:i] = piece  # insert
    if not chance(rng, 80) and len(lines) > 1:  # and maybe drop a line
        del lines[rng.randrange(len(lines))]
    return "\n".join(lines)


def gen_mutate(rng: Rng, corpus: Sequence[str]) -> str:
    src = rng.choice(corpus)
    for _ in range(rng.randint(1, 3)):
        r = rng.randrange(100)
        if r < 30:
            src = mutate_chars(src, rng)
        elif r < 80:
            src = mutate_tokens(src, rng)
        else:
            src = splice_lines(src, rng, corpus)
    return src


# --- token streams ------------------------------------------------------------------------

# Where a stream goes: bare, at the top level before a valid entry, or inside an entry.
TOKEN_WRAPS = ["{}", "{}\nfloat shade(vec2 uv) {{ return 0.0; }}\n",
               "float shade(vec2 uv) {{\n{}\nreturn 0.0;\n}}\n",
               "float shade(vec2 uv) {{\nreturn {};\n}}\n"]


def gen_tokens(rng: Rng) -> str:
    pool = rng.choice(TOKEN_POOLS)
    toks = [rng.choice(pool) for _ in range(rng.randint(0, 40))]
    body = "".join(t + rng.choice([" ", " ", "", "\n"]) for t in toks)
    return rng.choice(TOKEN_WRAPS).format(body)


# --- the check ----------------------------------------------------------------------------

CARET_RE = re.compile(r"[ \t]*\^~*")


def location_problem(err: ShaderError, source: str, filename: str) -> str | None:
    """Why ``err`` is not properly located in ``source`` (None when it is): a ShaderError
    must carry a span inside the file, and its text must show that line and a caret."""
    span = err.span
    if span is None:  # whole-file problems (no entry clbl knows) name the file alone
        return None if err.filename == filename and str(err).startswith(f"{filename}: ") \
            else "no span"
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
        if shown[1] != shown_text(line_text):  # (control characters as their escapes)
            return "wrong source line shown"
        if not CARET_RE.fullmatch(shown[2]):
            return "no caret under the source line"
    return None


def run_front_end(source: str, filename: str = "fuzz.glsl") -> tuple[ShaderError | None,
                                                                     str | None]:
    """Run ``from_source``: (None, None) when accepted, else (the ShaderError, its
    :func:`location_problem`).  Any other exception propagates: it is a front-end bug."""
    try:
        from_source(source, filename)
    except ShaderError as err:
        return err, location_problem(err, source, filename)
    return None, None
