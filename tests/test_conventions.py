"""Shaders as people write them (tests/conventions/: our own, each in one community's style):
each is read in the convention of its folder, draws at one sample per pixel what Mesa GL draws
of the same source run as its environment runs it, band-limits, and exports back in its own
convention, validated as that environment compiles it; the exported shader drawn by GL is
clbl's band-limited shader."""

from __future__ import annotations

import shlex
import warnings
from pathlib import Path

import numpy as np
import pytest

from clbl.bandlimit.transform import bandlimit
from clbl.export.conventions import file_name
from clbl.export.forms import export_all
from clbl.export.validate import check_all
from clbl.ir.evaluate import evaluate_ir
from clbl.lang.interp import evaluate
from clbl.lang.conventions import SourceOptions, parse_uniform
from clbl.render import ShaderProgram
from clbl.shader import load
from clbl.lang import conventions as C
from clbl.testing.glharness import (DEFAULT_TIME, assert_agrees, canvas_uv, clbl_pixels, draw,
                                    gl_pixels, uniform_values)

CORPUS = Path(__file__).parent / "conventions"
FILES = sorted(p for p in CORPUS.glob("*/*.*") if p.parent.name != "include")
W, H = 40, 28  # the canvas: pixel coordinates are uv * (W, H)
#: files that spell another's program differently (overloads renamed): the same results
SAME_PROGRAM = {"lygia_stripes_no_overload.glsl": "lygia_stripes.glsl",
                "webgl_vnoise_no_overload.glsl": "webgl_vnoise.glsl"}


def options(path: Path, canvas=(W, H)) -> SourceOptions:
    """The options its ``// clbl:`` header line gives, on the test canvas."""
    words = []
    for line in path.read_text().splitlines()[:4]:
        if line.startswith("// clbl:"):
            words = shlex.split(line[len("// clbl:"):])
    opts = {"uniforms": {}, "defines": {}, "include_dirs": []}
    it = iter(words)
    for word in it:
        value = next(it)
        if word == "--uniform":
            name, parsed = parse_uniform(value)
            opts["uniforms"][name] = parsed
        elif word == "-I":
            opts["include_dirs"].append(CORPUS / value)
        elif word == "-D":
            name, _, text = value.partition("=")
            opts["defines"][name] = text or "1"
        else:
            opts[word.lstrip("-")] = value
    return SourceOptions(opts.get("convention"), opts.get("entry"), opts.get("output"),
                         opts["uniforms"], canvas, opts["defines"], tuple(opts["include_dirs"]))


def ids(paths):
    return [f"{p.parent.name}/{p.name}" for p in paths]


ACCEPTED = FILES


@pytest.fixture(scope="module")
def gl_context():
    import moderngl

    ctx = moderngl.create_standalone_context(backend="egl")
    yield ctx
    ctx.release()


def test_the_corpus_covers_every_convention():
    folders = {p.parent.name for p in FILES}
    assert folders == {"shadertoy", "glsl", "threejs", "godot", "function"}
    assert len(FILES) >= 25


@pytest.mark.parametrize("path", ACCEPTED, ids=ids(ACCEPTED))
def test_read_in_its_convention(path):
    shader = load(path, options(path))
    assert shader.source.convention == path.parent.name
    assert shader.candidates  # a pattern: something to band-limit


@pytest.mark.parametrize("name", sorted(SAME_PROGRAM))
def test_spellings_of_one_program_band_limit_alike(name):
    """Overloads renamed, a parameter renamed: the same shader, the same band-limited one."""
    folder = CORPUS / "function"
    a, b = (load(folder / n, options(folder / n)) for n in (name, SAME_PROGRAM[name]))
    inputs = _pixels(a) | {"sigma": np.tile(np.float32([0.01, 0.02]), (W * H, 1))}
    for root_a, root_b in ((a.root, b.root), (bandlimit(a.root, "all", "gauss").root,
                                             bandlimit(b.root, "all", "gauss").root)):
        np.testing.assert_array_equal(ShaderProgram(root_a).evaluate(inputs),
                                      ShaderProgram(root_b).evaluate(inputs))


def _pixels(shader, n=W * H):
    ys, xs = np.mgrid[0:H, 0:W] + 0.5
    return {"uv": canvas_uv(shader, xs.ravel() / W, ys.ravel() / H),
            "time": np.full(n, 2.0, np.float32)}


@pytest.mark.parametrize("path", ACCEPTED, ids=ids(ACCEPTED))
def test_draws_what_gl_draws(path, gl_context):
    shader = load(path, options(path))
    got = clbl_pixels(shader, W, H)
    want = gl_pixels(shader, path.read_text(), W, H, ctx=gl_context, directory=path.parent)
    interp = np.asarray(evaluate(shader.checked, _pixels(shader)), np.float32).reshape(got.shape)
    assert_agrees(got, want, interp, "clbl's 1 spp against GL's")


@pytest.mark.parametrize("path", ACCEPTED, ids=ids(ACCEPTED))
def test_exported_in_its_convention_draws_the_band_limited_shader(path, gl_context):
    """The export of the source's convention, validated as its environment compiles it and
    drawn by GL (sigma from dFdx/dFdy of uv = pixel / canvas: 0.5 / canvas), is the shader
    clbl band-limited."""
    shader = load(path, options(path))
    root = bandlimit(shader.root, "all", "gauss").root
    files = export_all(root, f"{path.name}: band-limited by clbl", ("source", "glsl"),
                       shader.source)
    name = file_name(shader.source)
    assert name in files
    check_all(files, shader.source)
    if shader.source.convention == "function":
        got = draw(*function_environment(files[name], shader), W, H, gl_context)
        got = got[..., :3] if shader.channels == 3 else got[..., :1]
    else:  # run as the original ran (its uniforms, inputs and outputs are the export's)
        got = gl_pixels(shader, files[name], W, H, ctx=gl_context)
    span = canvas_uv(shader, np.ones(1), np.ones(1))[0]  # uv units per canvas
    # (dFdx and dFdy of uv = pixel / canvas: an axis-aligned footprint, no cross term)
    inputs = _pixels(shader) | {"sigma": np.tile(np.float32(0.5 * span / [W, H]), (W * H, 1)),
                                "sigma_st": np.zeros(W * H, np.float32)}
    want = np.asarray(ShaderProgram(root).evaluate(inputs), np.float32).reshape(got.shape)
    numpy = np.asarray(evaluate_ir(root, inputs), np.float32).reshape(got.shape)
    assert_agrees(want, got, numpy, "the export drawn by GL against clbl's band-limited shader")


def function_environment(text: str, shader):
    """A fragment shader calling the exported ``NAME_bl(coordinate, sigma, ...)`` at each
    pixel with the original's uniform values and a footprint of half a pixel."""
    source = shader.source
    fn = source.program.entry_function(source.choice.author_entry)
    coord = C.coordinate(fn)
    args = ["clbl_uv" if coord.type_name == "vec2" else "vec3(clbl_uv, 0.0)",
            f"vec2({0.5 / W!r}, {0.5 / H!r})"]
    if "sigma_st" in text.split(f"{fn.name}_bl(", 1)[1].split(")", 1)[0]:
        args.append("0.0")  # (the footprint's cross term, where the export reads it)
    args += [p.name for p in fn.params if p is not coord and not p.writes]
    decls = "".join(f"uniform {p.type_name} {p.name};\n" for p in fn.params
                    if p is not coord and not p.writes)
    fragment = ("#version 450 core\n" + decls + text + "in vec2 clbl_uv;\nout vec4 clbl_out;\n"
                f"void main() {{ clbl_out = "
                f"{C.vec4_of(f'{fn.name}_bl({chr(44).join(args)})', C.colour_type(source.choice, source.program))}; }}\n")
    values = uniform_values(shader, W, H, DEFAULT_TIME)
    return fragment, "450 core", "clbl_uv", values


# ---------------------------------------------------------------- from the command line

@pytest.fixture
def runner():
    from click.testing import CliRunner

    return CliRunner()


def test_check_names_the_convention_its_inputs_and_the_canvas(runner):
    from clbl.cli import main

    path = CORPUS / "godot" / "pulsing_dots.gdshader"
    result = runner.invoke(main, ["check", str(path), "--canvas", "256x128"])
    assert result.exit_code == 0, result.output
    first, inputs, canvas = result.output.splitlines()[:3]
    assert "godot: a Godot shader" in first and "entry fragment()" in first
    assert inputs.startswith("inputs: uv") and "TIME = the scene's time" in inputs
    assert "canvas 256x128 over 8 texture units" in canvas


def test_a_result_records_how_its_shader_was_read_and_exports_from_it(runner, tmp_path):
    """-I, -D, --uniform and --entry reach the result: clbl export of the result directory
    reloads the same shader (its preprocessed copy) and writes the same export."""
    from clbl.cli import main

    path = CORPUS / "function" / "lygia_stripes.glsl"
    args = ["--entry", "stripes", "--uniform", "width=0.3", "-I", str(CORPUS / "include"),
            "-D", "CLBL_UNUSED=1", "--size", "32x32"]
    out = tmp_path / "bl"
    result = runner.invoke(main, ["bandlimit", str(path), *args, "-o", str(out)])
    assert result.exit_code == 0, result.output
    import json

    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["source_options"] | {"canvas": None} == {
        "convention": "function", "entry": "stripes", "output": None,
        "uniforms": {"width": [0.3]}, "canvas": None, "canvas_span": 8.0}
    copy = out / metrics["shader_preprocessed"]["file"]
    assert "#include" not in copy.read_text() and "rotate2" in copy.read_text()
    direct, again = tmp_path / "direct", tmp_path / "again"
    assert runner.invoke(main, ["export", str(out), "--target", "source", "-o", str(again)]
                         ).exit_code == 0
    assert runner.invoke(main, ["export", str(path), *args[:-2], "--target", "source", "-o",
                                str(direct)]).exit_code == 0
    body = [(d / "stripes_bl.glsl").read_text().split("\n", 1)[1] for d in (direct, again)]
    assert body[0] == body[1]


def test_an_experiment_config_reads_a_shader_in_its_convention(tmp_path):
    from clbl.experiments.config import experiment_from_dict
    from clbl.experiments.schema import source_options

    config = experiment_from_dict({
        "shader": str(CORPUS / "threejs" / "tinted_checker.frag"),
        "source": {"uniforms": {"uColor": [0.95, 0.45, 0.1], "uScale": 10},
                   "canvas": [640, 360], "canvas_span": 4.0}})
    options_ = source_options(config)
    assert options_.uniforms == {"uColor": (0.95, 0.45, 0.1), "uScale": (10,)}
    shader = load(config.shader, options_)
    assert shader.source.convention == "threejs" and shader.source.options.span == 4.0
    assert shader.source.uniforms["uScale"].value == (10.0,)


def test_what_reads_only_time_and_uniforms_is_never_a_candidate():
    from clbl.shader import from_source

    shader = from_source("void mainImage(out vec4 c, in vec2 p) {\n"
                         "    float pulse = step(0.5, fract(iTime));\n"
                         "    float band = step(0.5, fract(p.x / 16.0));\n"
                         "    c = vec4(vec3(pulse * band), 1.0);\n}\n", "t.glsl")
    lines = {c.span.line for c in shader.candidates}
    assert lines == {3}  # the band's, not the pulse's


def test_a_name_another_convention_provides_says_which(runner, tmp_path):
    from clbl.shader import from_source

    with pytest.raises(Exception) as info:
        from_source("void main() { gl_FragColor = vec4(sin(u_time)); }", "m.frag")
    text = str(info.value)
    assert "undeclared variable 'u_time'" in text and "uniform float u_time;" in text
    # Shadertoy's own, in a main() of the years before mainImage, are its player's
    shader = from_source("void main() { gl_FragColor = vec4(sin(iTime)); }", "m.frag")
    assert shader.source.uniforms["iTime"].input == "time"
    with pytest.raises(Exception) as info:
        from_source("void mainImage(out vec4 c, in vec2 p) { c = vec4(TIME); }", "m.glsl")
    assert "--convention godot" in str(info.value)


def test_a_uniform_the_shader_never_reads_needs_no_value():
    """Authors leave uniforms they stopped using (a colour overwritten below): it reads 0 and
    asks for nothing."""
    from clbl.shader import from_source

    text = ("#version 300 es\nprecision highp float;\nuniform vec3 u_tint;\nuniform float time;\n"
            "in vec2 vUv;\nout vec4 outColor;\nvoid main() {\n"
            "    outColor = vec4(vec3(fract(vUv.x * 4.0 - time)), 1.0);\n}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        shader = from_source(text, "stripes.frag")
    assert shader.source.uniforms["u_tint"].source == "unused"


def test_a_uniform_read_but_never_set_is_gl_s_zero_with_a_located_warning():
    """three.js leaves a ShaderMaterial's uniforms that JavaScript never sets at GL's 0, and
    authors test for it: such a shader runs as found, as it does there, and the warning at
    the declaration says how to give a value."""
    from clbl.render import ShaderProgram
    from clbl.scene import view_set
    from clbl.shader import from_source
    from clbl.source.errors import ShaderWarning

    text = ("uniform float uFrequency;\nuniform vec3 uColor;\nvarying vec2 vUv;\n"
            "void main() {\n    float f = uFrequency > 0.0 ? uFrequency : 10.0;\n"
            "    vec3 c = length(uColor) > 0.0 ? uColor : vec3(1.0, 0.5, 0.0);\n"
            "    gl_FragColor = vec4(c * step(0.5, fract(vUv.x * f)), 1.0);\n}\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        unset = from_source(text, "bands.frag")
    shown = [w.message for w in caught if isinstance(w.message, ShaderWarning)]
    assert [(w.span.line, w.span.column) for w in shown] == [(1, 15), (2, 14)]
    assert "uniform 'uFrequency' has no value: it reads 0" in shown[0].message
    assert "--uniform uFrequency=VALUE" in shown[0].message
    assert unset.source.uniforms["uColor"].source == "unset"
    spelled = from_source(text.replace("uniform float uFrequency;", "uniform float uFrequency = 0.0;")
                          .replace("uniform vec3 uColor;", "uniform vec3 uColor = vec3(0.0);"),
                          "bands.frag")
    views = view_set("paper", 32, 32)[:1]
    a, b = (ShaderProgram(s.root).render_1spp(views) for s in (unset, spelled))
    assert np.array_equal(a, b) and a.max() > 0.5  # the author's fallbacks: orange bands


def test_unset_uniforms_that_leave_one_colour_are_an_error_at_the_first():
    """A colour uniform times the pattern, at GL's 0, is black everywhere: nothing to
    band-limit, so an error at the first unset uniform naming them all, not a black result."""
    from clbl.shader import from_source
    from clbl.source.errors import ShaderError

    text = ("uniform vec3 color;\nuniform float gain;\nvarying vec2 vUv;\nvoid main() {\n"
            "    float rings = fract(length(vUv - 0.5) * 12.0);\n"
            "    gl_FragColor = vec4(color * rings * gain, 1.0);\n}\n")
    with pytest.raises(ShaderError) as info:
        from_source(text, "wood.frag")
    err = info.value
    assert (err.span.line, err.span.column) == (1, 14)
    assert "with 'color', 'gain' at 0" in str(err) and "--uniform color=VALUE" in str(err)
    given = from_source(text, "wood.frag", SourceOptions(uniforms={"color": (1.0, 0.5, 0.2),
                                                                   "gain": (1.0,)}))
    assert given.source.uniforms["color"].source == "given"
