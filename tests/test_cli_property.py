"""Property test: every clbl command, given a generated bad option or bad file, exits non-zero
with a short error and no traceback.

Each example starts from a small valid invocation of one command (check, render, bandlimit,
search, export, run, sweep, demo) and spoils exactly one thing: an option value outside its
range or of the wrong kind (negative, NaN, infinite, huge, junk text), the output folder
(unwritable, under a file), the shader (not UTF-8, junk, mutated until invalid, too large,
missing), a result directory (for export), a config (not UTF-8, junk YAML, an unknown key,
a bad value at a dotted key), or the device spec.  The command runs in-process through
click's CliRunner and must then

* exit non-zero, by ``sys.exit`` (any other exception is a traceback),
* print to stderr one message line (``error: ...``, or click's usage block ending in one
  ``Error: ...`` line), or a located block: ``file:line:col: kind: message`` (a shader) or
  ``error: file:line: key: message`` (a config), the source line and a caret line,
* and, for a bad config value, name the file, its line and the dotted key.

Every spoiled input is refused before any rendering (``clbl.protocol.evaluate`` fails the
test if called), which is what keeps the examples fast: tens of milliseconds each.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
import uuid
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clbl.bandlimit.widths import CHOICES as WIDTH_CHOICES
from clbl.cli import EXIT_INTERNAL, main
from clbl.source.errors import ShaderError
from clbl.source import MAX_SOURCE_BYTES
from clbl.shader import from_source
from clbl.testing.fuzz import gen_mutate, shader_corpus

ROOT = Path(__file__).resolve().parents[1]
STEP = ROOT / "shaders" / "step.glsl"
CORPUS = shader_corpus(ROOT / "shaders")

# CI runs the whole suite on 2 cores: a few dozen examples per command keep this to seconds;
# CLBL_CLI_EXAMPLES=2000 searches deeper
EXAMPLES = int(os.environ.get("CLBL_CLI_EXAMPLES", "0")) or (
    25 if os.environ.get("CI", "").lower() == "true" else 40)
PROPERTY = settings(max_examples=EXAMPLES, deadline=None, derandomize=False,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                           HealthCheck.data_too_large])

# ---------------------------------------------------------------- bad values

# Text a user could type (argv cannot hold NUL; surrogates cannot be encoded).
TEXT = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\0"),
               max_size=12)
# Text YAML can hold in a quoted scalar (it refuses control characters in the file itself).
PRINTABLE = st.text(st.characters(whitelist_categories=("L", "N", "P", "S", "Zs")), max_size=12)


def _parses(kind, text: str) -> bool:
    try:
        kind(text)
    except (ValueError, OverflowError):
        return False
    return True


def int_outside(lo: int | None, hi: int | None):
    """Integers outside [lo, hi] as text, or text that is no integer at all."""
    parts = [TEXT.filter(lambda t: not _parses(int, t))]
    if lo is not None:
        parts.append(st.integers(max_value=lo - 1).map(str))
    if hi is not None:
        parts.append(st.integers(min_value=hi + 1).map(str))
    return st.one_of(*parts)


def float_outside(lo: float, hi: float):
    """Floats outside [lo, hi] (NaN and infinities among them) as text, or no float at all."""
    bad = st.one_of(st.sampled_from(["nan", "inf", "-inf", "NaN", "1e309"]),
                    st.floats(max_value=lo, exclude_max=True).map(repr),
                    st.floats(min_value=hi, exclude_min=True).map(repr))
    return st.one_of(bad, TEXT.filter(lambda t: not _parses(float, t)))


def not_one_of(*valid: str):
    return TEXT.filter(lambda t: t not in valid)


def _valid_size(text: str) -> bool:
    m = re.fullmatch(r"\s*(\d+)\s*x\s*(\d+)\s*", text.lower())
    return bool(m) and int(m.group(1)) > 0 and int(m.group(2)) > 0 and int(m.group(1)) * int(
        m.group(2)) <= 1 << 24


BAD_SIZE = st.one_of(
    TEXT.filter(lambda t: not _valid_size(t)),
    st.tuples(st.integers(-5, 0), st.integers(-5, 64)).map(lambda wh: f"{wh[0]}x{wh[1]}"),
    st.tuples(st.integers(20_000, 10**7), st.integers(20_000, 10**7)).map(
        lambda wh: f"{wh[0]}x{wh[1]}"),  # refused by memory, with the need stated
)

BAD_REPLACE = st.one_of(
    TEXT.filter(lambda t: t not in ("all", "none") and not re.fullmatch(r"[\d\s,]*\d[\d\s,]*", t)
                or t.strip() == ""),
    st.integers(1000, 10**6).map(str),  # step.glsl has a few candidates, not a thousand
    st.just(" , "),
)
BAD_ENTRY = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,10}", fullmatch=True).filter(
    lambda t: t != "shade")
BAD_DEVICE = st.one_of(st.tuples(TEXT, TEXT.filter(lambda t: not t.strip().isdigit())).map(
    lambda p: f"{p[0]}:{p[1]}"), st.sampled_from(["pocl:-1", "pocl:x", ":", "a:b:c"]))

# ---------------------------------------------------------------- bad files

BIG = ("float shade(vec2 uv) { return uv.x; }\n" + "// padding\n" * (MAX_SOURCE_BYTES // 10)
       ).encode()


def _invalid_shader(text: str) -> bool:
    try:
        from_source(text, "bad.glsl")
    except ShaderError:
        return True
    return False


BAD_SHADER = st.one_of(
    st.tuples(st.binary(max_size=200), st.binary(max_size=200)).map(
        lambda p: p[0] + b"\xff" + p[1]),  # never UTF-8
    st.builds(gen_mutate, st.randoms(use_true_random=False), st.just(CORPUS)).filter(
        _invalid_shader).map(str.encode),
    TEXT.filter(_invalid_shader).map(str.encode),
    st.sampled_from([b"", BIG, b"float shade(vec2 uv) { return 017 + 08; }",
                     b"float f(vec2 uv) { return uv.x; }"]),
)

EXPERIMENT = f"shader: {STEP}\nscene: {{size: 16}}\noutput: {{export_glsl: false}}\n"
SWEEP = f"name: s\nbase:\n  shader: {STEP}\n  scene: {{size: 16}}\ngrid:\n  search.seed: [0]\n"


def _yaml_value(text: str) -> str:
    return "'" + text.replace("'", "''") + "'"


# (dotted key, bad values) of an experiment: each value breaks the schema at that key
BAD_FIELDS = {
    "scene.size": st.one_of(st.integers(max_value=15), st.integers(min_value=4097),
                            st.sampled_from([".nan", "1.5", "'256'", "[]"])),
    "scene.sigma_px": st.sampled_from([".nan", ".inf", "-.inf", "0", "-1", "'x'", "{}"]),
    "scene.train_views": PRINTABLE.filter(lambda t: t not in ("paper", "heldout")).map(_yaml_value),
    "scene.footprint": PRINTABLE.filter(lambda t: t not in ("diagonal", "l1")).map(_yaml_value),
    "protocol.spp_baseline": st.one_of(st.integers(max_value=1), st.just("'16'")),
    "protocol.spp_truth": st.integers(max_value=15),
    "search.seed": st.one_of(st.integers(max_value=-1), st.just("1.5")),
    "search.kernel": PRINTABLE.filter(lambda t: t not in ("gauss", "box", "tent")).map(_yaml_value),
    "search.preset": PRINTABLE.filter(lambda t: t not in ("quick", "paper")).map(_yaml_value),
    "output.images": st.sampled_from(["3", "'yes'", "[]"]),
}


def _with_field(base: str, key: str, value) -> str:
    """``base`` (a flow-style experiment) plus ``key: value`` as a nested block."""
    section, name = key.split(".")
    lines = [line for line in base.splitlines() if not line.startswith(f"{section}:")]
    old = next((line for line in base.splitlines() if line.startswith(f"{section}:")), None)
    keep = {}
    if old:  # "scene: {size: 16}" -> keep its other keys
        for item in old.split("{", 1)[1].rstrip("}").split(","):
            k, v = item.split(":", 1)
            keep[k.strip()] = v.strip()
    keep[name] = str(value)
    lines.append(f"{section}:")
    lines += [f"  {k}: {v}" for k, v in keep.items()]
    return "\n".join(lines) + "\n"


BAD_CONFIG = st.one_of(
    st.tuples(st.binary(max_size=60), st.binary(max_size=60)).map(
        lambda p: p[0] + b"\n\xff\xfe" + p[1]),
    TEXT.map(lambda t: ("shader: [" + t).encode()),  # an unclosed flow sequence
    st.sampled_from([b"", b"- a\n- b\n", b"42\n", b"shader:\n", b"shader: missing.glsl\n",
                     b"shader: &a [*a]\n"]),
    st.from_regex(r"[a-z_]{1,10}", fullmatch=True).filter(
        lambda k: k not in ("name", "shader", "entry", "scene", "protocol", "search", "output",
                            "experiments", "grid", "base", "workers")).map(
        lambda k: (EXPERIMENT + f"{k}: 1\n").encode()),
)


@st.composite
def bad_field(draw, sweep: bool = False):
    """A config whose only fault is a bad value at one dotted key; (file text, key)."""
    key = draw(st.sampled_from(sorted(BAD_FIELDS)))
    value = draw(BAD_FIELDS[key])
    if not sweep:
        return _with_field(EXPERIMENT, key, value), key
    return SWEEP + f"  {key}: [{value}]\n", key


def bad_result_dir():
    """Files of a directory given to ``clbl export`` that is no usable result."""
    metrics = st.one_of(
        st.binary(max_size=40).map(lambda b: b + b"\xff"),
        st.sampled_from([b"", b"[]", b"{}", b'{"shader": 3}', b'{"shader": "missing.glsl"}',
                         f'{{"shader": "{STEP}"}}'.encode(),
                         f'{{"shader": "{STEP}", "replaced": "x", "kernel": "tent", '
                         f'"widths": "dataflow"}}'.encode(),
                         f'{{"shader": "{STEP}", "chosen": [7], "kernel": "tent", '
                         f'"coefficients": {{"7": [1]}}}}'.encode(),
                         f'{{"shader": "{STEP}", "replaced": [0], "kernel": "nope", '
                         f'"widths": "dataflow"}}'.encode()]))
    return st.one_of(metrics.map(lambda m: {"result/metrics.json": m}), st.just({"result/x": b""}))


# ---------------------------------------------------------------- invocations

OUT = "{dir}/out"
BAD_OUT = st.sampled_from(["/proc/clbl-no/out", "{dir}/file/out", "{dir}/file"])


def _options(base: list[str], bad: dict, files: dict | None = None) -> st.SearchStrategy:
    """``base`` (run with ``files``) with one option's value replaced (or added) by a bad one."""

    def spoil(item):
        option, value = item
        args = list(base)
        if option in args:
            args[args.index(option) + 1] = value
        else:
            args += [option, value]
        return args, dict(files or {})

    return st.one_of(*[st.tuples(st.just(o), s) for o, s in bad.items()]).map(spoil)


def _shader_file(args: list[str]) -> st.SearchStrategy:
    """``args`` with the shader replaced by a bad file (or a missing one, or a folder)."""
    files = BAD_SHADER.map(lambda data: ({"bad.glsl": data}, "{dir}/bad.glsl"))
    other = st.sampled_from([({}, "{dir}/missing.glsl"), ({"sub/x": b""}, "{dir}/sub")])
    return st.one_of(files, other).map(
        lambda fp: ([fp[1] if a == str(STEP) else a for a in args], fp[0]))


def _config_file(args: list[str], sweep: bool) -> st.SearchStrategy:
    def with_file(data):
        return args, {"config.yaml": data}

    located = bad_field(sweep).map(lambda tk: (args, {"config.yaml": tk[0].encode()}, tk[1]))
    return st.one_of(BAD_CONFIG.map(with_file), located)


RENDER = [str(STEP), "--size", "16x16", "--truth-spp", "16", "-o", OUT]
BANDLIMIT = [str(STEP), "--size", "16x16", "-o", OUT]
SEARCH = [str(STEP), "--size", "16", "-o", OUT]
EXPORT = [str(STEP), "-o", OUT]
RUN = ["{dir}/config.yaml", "-o", OUT]
DEMO = ["--shaders", "{dir}/shaders", "--size", "16x16", "-o", OUT]

CASES = {
    "check": st.one_of(_shader_file([str(STEP)]), _options([str(STEP)], {"--entry": BAD_ENTRY})),
    "render": st.one_of(_shader_file(RENDER), _options(RENDER, {
        "--spp": int_outside(2, 65536), "--views": not_one_of("paper", "heldout"),
        "--size": BAD_SIZE, "--truth-spp": int_outside(16, 1 << 20),
        "--sigma-px": float_outside(0.01, 100.0), "--footprint": not_one_of("diagonal", "l1"),
        "--entry": BAD_ENTRY, "-o": BAD_OUT})),
    "bandlimit": st.one_of(_shader_file(BANDLIMIT), _options(BANDLIMIT, {
        "--replace": BAD_REPLACE, "--kernel": not_one_of("gauss", "gaussian", "box", "tent"),
        "--widths": not_one_of(*WIDTH_CHOICES), "--views": not_one_of("paper", "heldout"),
        "--size": BAD_SIZE, "--entry": BAD_ENTRY, "-o": BAD_OUT})),
    "search": st.one_of(_shader_file(SEARCH), _options(SEARCH, {
        "--seed": int_outside(0, None), "--preset": not_one_of("quick", "paper"),
        "--kernel": not_one_of("gauss", "box", "tent"),
        "--objectives": not_one_of("error", "error,cost"), "--size": int_outside(16, 4096),
        "--widths": not_one_of("dataflow", "moments", "dataflow,moments"),
        "--entry": BAD_ENTRY, "-o": BAD_OUT})),
    "export": st.one_of(
        _shader_file(EXPORT),
        _options(EXPORT, {"--replace": BAD_REPLACE, "--kernel": not_one_of("gauss", "box", "tent"),
                          "--widths": not_one_of(*WIDTH_CHOICES), "--entry": BAD_ENTRY,
                          "-o": BAD_OUT}),
        bad_result_dir().map(lambda files: (["{dir}/result", "-o", OUT], files))),
    "run": st.one_of(_config_file(RUN, sweep=False),
                     BAD_OUT.map(lambda o: (["{dir}/config.yaml", "-o", o],
                                            {"config.yaml": EXPERIMENT.encode()}))),
    "sweep": st.one_of(_config_file(RUN, sweep=True),
                       int_outside(1, 256).map(lambda w: (RUN + ["--workers", w],
                                                          {"config.yaml": SWEEP.encode()})),
                       BAD_OUT.map(lambda o: (["{dir}/config.yaml", "-o", o],
                                              {"config.yaml": SWEEP.encode()}))),
    "demo": st.one_of(
        BAD_SHADER.map(lambda data: (DEMO, {"shaders/a.glsl": data,
                                            "shaders/b.glsl": STEP.read_bytes()})),
        st.just((DEMO, {"shaders/readme.txt": b"no shaders here"})),
        _options(DEMO, {"--size": BAD_SIZE, "--kernel": not_one_of("gauss", "box", "tent"),
                        "--widths": not_one_of(*WIDTH_CHOICES), "-o": BAD_OUT},
                 {"shaders/step.glsl": STEP.read_bytes()})),
}

# ---------------------------------------------------------------- the property

SHADER_HEAD = re.compile(r"\S.*:\d+:\d+: [a-z ]+: .+")
CONFIG_HEAD = re.compile(r"error: \S.*:\d+: .+")
CARET = re.compile(r"\s*\^~*")


def short_error(stderr: str) -> str | None:
    """Why ``stderr`` is not one short error message, or None when it is."""
    lines = stderr.rstrip("\n").split("\n")
    if not lines or not lines[0].strip():
        return "no message"
    if lines[0].startswith("Usage: "):  # click: usage, hint, blank, one Error: line
        ok = (len(lines) == 4 and lines[1].startswith("Try '") and not lines[2]
              and lines[3].startswith("Error: "))
        return None if ok else "click's usage block with more than one Error: line"
    if len(lines) == 1:
        return None
    body = lines[1:-1] if lines[-1].startswith("note: ") else lines[1:]
    if not (SHADER_HEAD.fullmatch(lines[0]) or CONFIG_HEAD.fullmatch(lines[0])):
        return "several lines, not a located error"
    if len(body) != 2 or not CARET.fullmatch(body[1]):
        return "a located error without its source line and caret"
    return None


@pytest.fixture(scope="module")
def work():
    folder = Path(tempfile.mkdtemp(prefix="clbl-cli-property-"))
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="module")
def no_rendering():
    """Every spoiled input must be refused before the renders start."""

    import importlib

    def evaluate(*args, **kwargs):
        raise AssertionError("a bad input was not refused before rendering")

    # (the modules that import it by name first, and patched too: one first imported while
    # the patch is on would keep the fake for every later test in this process)
    users = [(importlib.import_module(m), name) for m, name in (
        ("clbl.protocol", "evaluate"), ("clbl.api", "_evaluate"), ("clbl.ga.search", "evaluate"),
        ("clbl.testing.metamorphic", "evaluate"))]
    originals = [getattr(module, name) for module, name in users]
    for module, name in users:
        setattr(module, name, evaluate)
    yield
    for (module, name), original in zip(users, originals):
        setattr(module, name, original)


def invoke(work: Path, command: str, args: list[str], files: dict[str, bytes],
           device: str | None = None):
    folder = work / uuid.uuid4().hex[:12]
    folder.mkdir()
    (folder / "file").write_text("a file, not a folder")
    (folder / "shaders").mkdir()
    for name, data in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(data)
    argv = [a.replace("{dir}", str(folder)) for a in args]
    head = ["--device", device] if device is not None else []
    # main() sets CLBL_DEVICE from --device; the runner restores what the env had
    env = {"CLBL_DEVICE": os.environ.get("CLBL_DEVICE")}
    return CliRunner().invoke(main, [*head, command, *argv], env=env), folder


def check_result(result, located_key: str | None = None, config: Path | None = None):
    assert "Traceback" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}")
    assert result.exit_code != EXIT_INTERNAL, result.output  # (a bug in clbl, said as one)
    assert result.exit_code != 0, result.output
    problem = short_error(result.stderr)
    assert problem is None, f"{problem}:\n{result.stderr}"
    if located_key is not None:  # a bad config value: the file, its line and the key
        head = result.stderr.splitlines()[0]
        assert re.match(rf"error: {re.escape(str(config))}:\d+: ", head), head
        assert located_key in head, head


@pytest.mark.usefixtures("no_rendering")
@pytest.mark.parametrize("command", sorted(CASES))
@PROPERTY
@given(data=st.data())
def test_bad_input_gives_a_short_error(work, command, data):
    case = data.draw(CASES[command], label="case")
    args, files = case[0], case[1]
    result, folder = invoke(work, command, args, files)
    located = case[2] if len(case) == 3 else None
    check_result(result, located, folder / "config.yaml")


@pytest.mark.usefixtures("no_rendering")
@PROPERTY
@given(spec=BAD_DEVICE, command=st.sampled_from(sorted(CASES)))
def test_malformed_device_spec_gives_a_short_error(work, spec, command):
    valid = {"check": [str(STEP)], "render": RENDER, "bandlimit": BANDLIMIT, "search": SEARCH,
             "export": EXPORT, "run": RUN, "sweep": RUN, "demo": DEMO}[command]
    files = {"config.yaml": (SWEEP if command == "sweep" else EXPERIMENT).encode(),
             "shaders/step.glsl": STEP.read_bytes()}
    result, _ = invoke(work, command, valid, files, device=spec)
    check_result(result)
