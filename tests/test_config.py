"""Experiment/sweep configs: the shipped files load and expand, and every malformed
config fails with a ConfigError that names the dotted key and the line."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import pytest

from clbl.bandlimit.primitives import KERNELS
from clbl.experiments.config import (ConfigError, ExperimentConfig, SweepConfig, expand,
                                     experiment_from_dict, load_experiment, load_sweep)
from clbl.ga.presets import PRESETS
from clbl.scene import FOOTPRINT_CONVENTIONS, VIEW_SETS

ROOT = Path(__file__).resolve().parents[1]
PAPER = ["step", "ridges", "pulse", "noise1", "checker", "circles1", "wood", "brick", "noise2",
         "circles2", "perlin"]  # configs/paper.yaml: the paper's Table 2
DEMO = ["checker", "pulse", "ridges", "circles1", "perlin"]  # configs/demo.yaml


# ---------------------------------------------------------------- shipped configs

@pytest.mark.parametrize("name", PAPER)
def test_paper_experiment_loads(name):
    config = load_experiment(ROOT / "configs" / "paper" / f"{name}.yaml")
    assert config.name == name
    assert config.shader == (ROOT / "shaders" / f"{name}.glsl").resolve()
    assert (config.search.preset, config.search.kernel, config.search.seed) == ("paper", "tent", 0)
    assert config.scene == ExperimentConfig(shader=config.shader).scene  # defaults


@pytest.mark.parametrize("sweep, preset, names", [("paper", "paper", PAPER),
                                                  ("demo", "quick", DEMO)])
def test_shipped_sweeps_expand(sweep, preset, names):
    jobs = expand(load_sweep(ROOT / "configs" / f"{sweep}.yaml"))
    assert [job_id for job_id, _ in jobs] == names
    for job_id, data in jobs:
        assert json.loads(json.dumps(data)) == data  # plain JSON
        assert Path(data["shader"]).is_absolute() and Path(data["shader"]).is_file()
        assert data["search"]["preset"] == preset and data["scene"]["size"] == 256
        assert experiment_from_dict(data).name == job_id


def test_defaults_are_clbls():
    from clbl.protocol import Protocol

    c = ExperimentConfig(shader=ROOT / "shaders" / "checker.glsl")
    p = Protocol()
    assert (c.protocol.spp_truth, c.scene.sigma_px) == (p.spp_truth, p.sigma_px)
    assert c.scene.footprint in FOOTPRINT_CONVENTIONS and c.search.kernel in KERNELS
    assert c.search.preset in PRESETS and c.scene.train_views in VIEW_SETS
    assert c.entry is None and c.name == "checker" and c.search.objectives == ["error"]
    # the entry and the convention are the shader's own (detected when it is loaded)
    assert c.source.convention is None and c.source.canvas == [512, 512]


# ---------------------------------------------------------------- sweeps

@pytest.fixture
def tree(tmp_path):
    """tmp_path with two shaders and a valid experiment file, run from elsewhere."""
    (tmp_path / "s.glsl").write_text("float shade(vec2 uv) { return uv.s; }\n")
    (tmp_path / "t.glsl").write_text("float shade(vec2 uv) { return uv.t; }\n")
    (tmp_path / "exp.yaml").write_text("shader: s.glsl\n")
    return tmp_path


def write(directory: Path, text: str, name: str = "c.yaml") -> Path:
    path = directory / name
    path.write_text(text)
    return path


def test_grid_expands_in_order(tree):
    path = write(tree, "name: g\nexperiments: [exp.yaml]\nbase:\n  search: {preset: paper}\n"
                       "grid:\n  search.seed: [0, 1]\n  search.kernel: [box, tent]\n")
    jobs = expand(load_sweep(path))
    assert [j for j, _ in jobs] == ["s__kernel=box__seed=0", "s__kernel=box__seed=1",
                                    "s__kernel=tent__seed=0", "s__kernel=tent__seed=1"]
    assert {d["search"]["preset"] for _, d in jobs} == {"paper"}
    assert jobs == expand(load_sweep(path))  # deterministic


def test_grid_over_shaders_without_experiment_files(tree):
    path = write(tree, "name: g\ngrid:\n  shader: [s.glsl, t.glsl]\n  scene.size: [64]\n")
    jobs = expand(load_sweep(path))
    assert [j for j, _ in jobs] == ["s__size=64", "t__size=64"]
    assert [Path(d["shader"]) for _, d in jobs] == [tree / "s.glsl", tree / "t.glsl"]


def test_job_ids_are_unique_and_safe(tree):
    path = write(tree, "name: g\nexperiments: [exp.yaml, exp.yaml]\nbase: {name: 'a b/c'}\n"
                       "grid:\n  shader: [s.glsl, t.glsl]\n  search.objectives: [[error, cost]]\n")
    ids = [j for j, _ in expand(load_sweep(path))]
    assert len(set(ids)) == len(ids) == 4
    assert ids[0] == "a-b-c__shader=s__objectives=error+cost"
    assert all("/" not in j and " " not in j for j in ids)


def test_job_ids_of_any_name_are_valid_and_distinct(tree):
    """Names starting with + or = and names past 200 characters ended in a traceback (bad job
    id); they are ids now, the long ones cut with a digest of the whole."""
    from clbl.experiments.sweep import _normalize_jobs

    long_a, long_b = "n" * 230 + "a", "n" * 230 + "b"
    for name in ("+x", "=x", "._+x", long_a):
        path = write(tree, f"name: g\nexperiments: [exp.yaml]\nbase: {{name: '{name}'}}\n")
        jobs = expand(load_sweep(path))
        _normalize_jobs(jobs)  # (it raised for these)
        assert len(jobs[0][0]) <= 200 and jobs[0][0][0].isalnum()
    ids = [expand(load_sweep(write(tree, f"name: g\nexperiments: [exp.yaml]\nbase: {{name: "
                                         f"'{n}'}}\n")))[0][0] for n in (long_a, long_b)]
    assert ids[0] != ids[1]


def test_job_dicts_run_elsewhere(tree, tmp_path_factory, monkeypatch):
    jobs = expand(load_sweep(write(tree, "name: g\nexperiments: [exp.yaml]\n")))
    monkeypatch.chdir(tmp_path_factory.mktemp("elsewhere"))
    assert experiment_from_dict(jobs[0][1]).shader == (tree / "s.glsl").resolve()


def test_shader_falls_back_to_cwd(tree, monkeypatch):
    sub = tree / "sub"
    sub.mkdir()
    monkeypatch.chdir(tree)
    assert load_experiment(write(sub, "shader: s.glsl\n")).shader == (tree / "s.glsl").resolve()


def test_error_inside_experiment_file_points_there(tree):
    write(tree, "shader: s.glsl\nsearch:\n  kernel: boxx\n", "bad.yaml")
    with pytest.raises(ConfigError) as info:
        load_sweep(write(tree, "name: g\nexperiments: [bad.yaml]\n"))
    assert Path(info.value.path).name == "bad.yaml"
    assert (info.value.key, info.value.line) == ("search.kernel", 3)


def test_experiment_from_dict_errors_have_keys():
    with pytest.raises(ConfigError) as info:
        experiment_from_dict({"shader": str(ROOT / "shaders" / "pulse.glsl"),
                              "search": {"kernel": "gausian"}})
    assert (info.value.path, info.value.key, info.value.line) == ("<dict>", "search.kernel", None)
    assert str(info.value) == "<dict>: search.kernel: unknown kernel 'gausian'; known: gauss, box, tent"


# ---------------------------------------------------------------- malformed configs

S = "shader: s.glsl\n"
E = "name: w\nexperiments: [exp.yaml]\n"

# (id, loader, text, dotted key, line, words the message must hold)
BAD = [
    ("unknown-top-key", "exp", S + "sahder: s.glsl\n", "sahder", 2, ["valid keys: name, shader"]),
    ("unknown-nested-key", "exp", S + "search:\n  kernl: box\n", "search.kernl", 3,
     ["valid keys: preset, seed, kernel, objectives"]),
    ("size-string", "exp", S + "scene:\n  size: big\n", "scene.size", 3, ["integer", "'big'"]),
    ("size-quoted-number", "exp", S + "scene:\n  size: '256'\n", "scene.size", 3, ["integer"]),
    ("seed-list", "exp", S + "search:\n  seed: [1, 2]\n", "search.seed", 3, ["integer"]),
    ("seed-bool", "exp", S + "search:\n  seed: true\n", "search.seed", 3, ["integer"]),
    ("size-zero", "exp", S + "scene:\n  size: 0\n", "scene.size", 3, ["16"]),
    ("size-huge", "exp", S + "scene:\n  size: 100000\n", "scene.size", 3, ["4096"]),
    ("seed-negative", "exp", S + "search:\n  seed: -1\n", "search.seed", 3, ["0"]),
    ("name-dot", "exp", "name: .\n" + S, "name", 1, ["not the directory itself"]),
    ("name-newline", "exp", 'name: "a\\nb"\n' + S, "name", 1, ["printable"]),
    ("name-blank", "exp", "name: ' '\n" + S, "name", 1, ["with a space"]),
    ("name-trailing-space", "exp", "name: 'a/b '\n" + S, "name", 1, ["with a space"]),
    ("sigma-zero", "exp", S + "scene:\n  sigma_px: 0\n", "scene.sigma_px", 3, ["0.01"]),
    ("texture-scale-negative", "exp", S + "scene:\n  texture_scale: -2.0\n",
     "scene.texture_scale", 3, ["greater than 0"]),
    ("spp-truth-low", "exp", S + "protocol:\n  spp_truth: 8\n", "protocol.spp_truth", 3, ["16"]),
    # the CLI's ranges (clbl.limits): a truth of 1e14 samples allocated 364 TiB and crashed
    ("spp-truth-huge", "exp", S + "protocol:\n  spp_truth: 100000000000000\n",
     "protocol.spp_truth", 3, ["1048576"]),
    ("spp-baseline-huge", "exp", S + "protocol:\n  spp_baseline: 100000000000000\n",
     "protocol.spp_baseline", 3, ["65536"]),
    ("motion-spp-truth-huge", "exp", S + "scene:\n  motion:\n    spp_truth: 100000000000000\n",
     "scene.motion.spp_truth", 4, ["1048576"]),
    ("sigma-huge", "exp", S + "scene:\n  sigma_px: 1.0e+300\n", "scene.sigma_px", 3, ["100"]),
    ("workers-huge", "sweep", E + "workers: 100000\n", "workers", 3, ["256"]),
    ("unknown-kernel", "exp", S + "search:\n  kernel: gausian\n", "search.kernel", 3,
     ["unknown kernel 'gausian'; known: gauss, box, tent"]),
    ("unknown-preset", "exp", S + "search:\n  preset: fast\n", "search.preset", 3,
     ["unknown preset 'fast'; known: paper, quick"]),
    ("unknown-train-views", "exp", S + "scene:\n  train_views: training\n", "scene.train_views",
     3, ["unknown view set", "paper, heldout"]),
    ("unknown-heldout-views", "exp", S + "scene:\n  heldout_views: test\n",
     "scene.heldout_views", 3, ["unknown view set"]),
    ("unknown-footprint", "exp", S + "scene:\n  footprint: l2\n", "scene.footprint", 3,
     ["known: diagonal, l1"]),
    ("unknown-objective", "exp", S + "search:\n  objectives:\n    - error\n    - speed\n",
     "search.objectives[1]", 5, ["unknown objective 'speed'; known: error, cost"]),
    ("objectives-without-error", "exp", S + "search:\n  objectives: [cost]\n",
     "search.objectives", 3, ["include 'error'"]),
    ("bad-entry", "exp", S + "entry: shade it\n", "entry", 2, ["a GLSL name"]),
    ("bad-convention", "exp", S + "source:\n  convention: unity\n", "source.convention", 3,
     ["unknown convention 'unity'", "shadertoy"]),
    ("bad-uniform", "exp", S + "source:\n  uniforms:\n    u_scale: [1, 2, 3, 4, 5]\n",
     "source.uniforms.u_scale", 4, []),
    ("bad-canvas", "exp", S + "source:\n  canvas: [0, 512]\n", "source.canvas[0]", 3, []),
    ("bad-include", "exp", S + "source:\n  include: [no/such/dir]\n", "source.include[0]", 3,
     ["not a directory"]),
    ("output-not-bool", "exp", S + "output:\n  images: maybe\n", "output.images", 3, ["boolean"]),
    ("coverage-not-bool", "exp", S + "scene:\n  horizon_coverage: 2\n", "scene.horizon_coverage", 3,
     ["boolean"]),
    ("unknown-geometry", "exp", S + "scene:\n  geometry: torus\n", "scene.geometry", 3,
     ["unknown geometry 'torus'; known: plane, sphere, hyperboloid"]),
    ("scene-not-mapping", "exp", S + "scene: 5\n", "scene", 2, ["mapping with keys: size"]),
    ("missing-shader", "exp", "scene:\n  size: 64\n", "shader", 1, ["required"]),
    ("shader-not-found", "exp", "name: x\nshader: nope.glsl\n", "shader", 2, ["file not found"]),
    ("shader-is-directory", "exp", "shader: .\n", "shader", 1, ["file not found"]),
    ("yaml-unclosed-list", "exp", S + "scene: [1, 2\n", "", 3, ["invalid YAML", "line 2"]),
    ("yaml-bad-colon", "exp", S + "scene:\n  size: 64: 2\n", "", 3, ["invalid YAML"]),
    ("yaml-unclosed-quote", "exp", S + "name: 'abc\n", "", 3, ["invalid YAML"]),
    ("yaml-tab", "exp", S + "scene:\n\tsize: 64\n", "", 3, ["'\\t'"]),
    ("yaml-indentation", "exp", S + "scene:\n  size: 64\n sigma_px: 1\n", "", 4, ["invalid YAML"]),
    ("yaml-undefined-alias", "exp", S + "scene: *base\n", "", 2, ["alias"]),
    ("yaml-two-documents", "exp", S + "---\n" + S, "", 2, ["single document"]),
    ("yaml-python-tag", "exp", "shader: !!python/object:os.system x\n", "", 1, ["constructor"]),
    ("duplicate-key", "exp", S + "scene:\n  size: 64\n  size: 128\n", "scene.size", 4,
     ["duplicate key 'size' (first at line 3)"]),
    ("duplicate-top-key", "exp", S + "entry: a\n" + S, "shader", 3, ["duplicate"]),
    ("non-string-key", "exp", S + "scene:\n  1: 64\n", "scene.1", 3, ["strings"]),
    ("top-level-list", "exp", "- shader: s.glsl\n", "", 1, ["mapping", "list"]),
    ("top-level-scalar", "exp", "shader\n", "", 1, ["mapping", "str"]),
    ("empty-file", "exp", "", "", 1, ["empty"]),
    ("only-comments", "exp", "# nothing here\n", "", 1, ["empty"]),
    ("sweep-missing-name", "sweep", "experiments: [exp.yaml]\n", "name", 1, ["required"]),
    ("sweep-unknown-key", "sweep", E + "jobs: 3\n", "jobs", 3, ["valid keys: name, experiments"]),
    ("sweep-workers-zero", "sweep", E + "workers: 0\n", "workers", 3, ["1"]),
    ("grid-unknown-key", "sweep", E + "grid:\n  search.kernl: [box]\n", "grid.search.kernl", 4,
     ["unknown grid key", "search.kernel"]),
    ("grid-non-leaf-key", "sweep", E + "grid:\n  search: [{}]\n", "grid.search", 4,
     ["unknown grid key"]),
    ("grid-value-invalid", "sweep", E + "grid:\n  search.kernel:\n    - box\n    - gausian\n",
     "grid.search.kernel[1]", 6, ["unknown kernel 'gausian'"]),
    ("grid-value-wrong-type", "sweep", E + "grid:\n  scene.size: [64, x]\n", "grid.scene.size[1]",
     4, ["integer"]),
    ("grid-objectives-item", "sweep", E + "grid:\n  search.objectives:\n    - [error]\n"
     "    - [error, speed]\n", "grid.search.objectives[1][1]", 6, ["unknown objective"]),
    ("grid-not-a-list", "sweep", E + "grid:\n  search.seed: 3\n", "grid.search.seed", 4, ["list"]),
    ("grid-empty-list", "sweep", E + "grid:\n  search.seed: []\n", "grid.search.seed", 4,
     ["at least one"]),
    ("grid-shader-missing", "sweep", "name: w\ngrid:\n  shader:\n    - s.glsl\n    - u.glsl\n",
     "grid.shader[1]", 5, ["file not found"]),
    ("grid-not-mapping", "sweep", E + "grid: [a]\n", "grid", 3, ["mapping"]),
    ("experiments-missing", "sweep", "name: w\nexperiments:\n  - exp.yaml\n  - nope.yaml\n",
     "experiments[1]", 4, ["file not found"]),
    ("experiments-not-list", "sweep", "name: w\nexperiments: exp.yaml\n", "experiments", 2,
     ["list"]),
    ("base-unknown-key", "sweep", E + "base:\n  search:\n    kernl: box\n", "base.search.kernl",
     5, ["valid keys: preset, seed"]),
    ("base-unknown-top-key", "sweep", E + "base:\n  scenes: {}\n", "base.scenes", 4,
     ["valid keys: name, shader"]),
    ("base-bad-value", "sweep", E + "base:\n  scene:\n    size: 0\n", "base.scene.size", 5, ["16"]),
    ("base-section-not-mapping", "sweep", E + "base:\n  search: quick\n", "base.search", 4,
     ["mapping"]),
    ("no-shader-anywhere", "sweep", "name: w\nbase:\n  scene: {size: 64}\n", "experiments", 1,
     ["shader"]),
]


@pytest.mark.parametrize("loader, text, key, line, words",
                         [case[1:] for case in BAD], ids=[case[0] for case in BAD])
def test_malformed_config(tree, loader, text, key, line, words):
    path = write(tree, text)
    load = load_experiment if loader == "exp" else load_sweep
    with pytest.raises(Exception) as info:
        load(path)
    error = info.value
    assert type(error) is ConfigError, f"{type(error).__name__}: {error}"  # nothing raw leaks
    assert error.__cause__ is None and (error.__context__ is None or error.__suppress_context__)
    assert (error.path, error.key, error.line) == (str(path), key, line), str(error)
    for word in words:
        assert word in error.message, str(error)
    text = str(error)
    assert text.startswith(f"{path}:{line}: " + (f"{key}: " if key else ""))
    assert "pydantic" not in text and "errors.pydantic.dev" not in text


def test_a_float_without_a_dot_is_a_number(tree):
    """YAML 1.2's 5e-1 (YAML 1.1, PyYAML's, made it the string '5e-1')."""
    config = load_experiment(write(tree, S + "scene:\n  sigma_px: 5e-1\n  texture_scale: 2E+0\n"))
    assert config.scene.sigma_px == 0.5 and config.scene.texture_scale == 2.0


def test_cases_are_many_and_distinct():
    assert len(BAD) >= 25 and len({case[0] for case in BAD}) == len(BAD)


def test_error_shows_line_and_caret(tree):
    with pytest.raises(ConfigError) as info:
        load_experiment(write(tree, S + "search:\n  kernel: gausian\n"))
    assert str(info.value).splitlines() == [
        f"{tree / 'c.yaml'}:3: search.kernel: unknown kernel 'gausian'; known: gauss, box, tent",
        "      kernel: gausian",
        "              ^",
    ]


def test_unreadable_files_are_config_errors(tree):
    with pytest.raises(ConfigError, match="cannot read"):
        load_experiment(tree / "absent.yaml")
    (tree / "bin.yaml").write_bytes(b"\xff\xfe\x00shader")
    with pytest.raises(ConfigError, match="cannot read"):
        load_sweep(tree / "bin.yaml")
    with pytest.raises(ConfigError, match="mapping"):
        experiment_from_dict(["shader"])


def test_a_config_past_the_size_cap_is_refused_unread():
    """``clbl run /dev/zero`` ate memory; a 6 MB YAML list loaded for over 100 s."""
    with pytest.raises(ConfigError, match="it is over 1024 KiB"):
        load_experiment("/dev/zero")


def test_config_error_pickles():
    error = ConfigError("a.yaml", "search.seed", 3, "bad", column=2, source="  seed: x")
    again = pickle.loads(pickle.dumps(error))
    assert (again.path, again.key, again.line, str(again)) == ("a.yaml", "search.seed", 3, str(error))


def test_models_are_frozen():
    sweep = SweepConfig(name="s", grid={"shader": [str(ROOT / "shaders" / "ridges.glsl")]})
    with pytest.raises(Exception):
        sweep.workers = 3
