"""Runs that meet Ctrl-C, kill -9, hostile configs and moved or tampered results.

Ctrl-C at any phase of ``clbl search``/``clbl run`` ends in a metrics.json marked
"interrupted" and exit status 130; a YAML alias bomb is a located config error, not a hang;
results reload from their own copy of the shader, checked by its sha256; a killed sweep
leaves no process behind, an interrupted one a clean message and a marked sweep.json.
Processes started here are stopped here (each test's fixture kills its process group).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import sweep_jobs
from click.testing import CliRunner

from clbl.cli import EXIT_CONFIG, main
from clbl.experiments.config import load_experiment
from clbl.experiments.sweep import EVENTS_FILE, SweepSummary, run_sweep
from clbl.interrupt import EXIT_INTERRUPTED, PAUSE_ENV
from clbl.testing.tools import (INTERRUPTED_COMMANDS, TINY_EXPERIMENT, as_from_a_terminal,
                                group_alive, interrupt_arguments, python_calls, thread_count,
                                wait_for)

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests"


@pytest.fixture
def clbl(tmp_path):
    """Start ``python -m clbl.cli ARGS`` in its own session; every one is killed at the end."""
    started = []

    def start(*args, env=None, cwd=ROOT):
        proc = subprocess.Popen([sys.executable, "-m", "clbl.cli", *map(str, args)], cwd=cwd,
                                env={**os.environ, **(env or {})}, start_new_session=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                preexec_fn=as_from_a_terminal)
        started.append(proc)
        return proc

    yield start
    for proc in started:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.communicate(timeout=10)
        wait_for(lambda: not group_alive(proc.pid), 15, "the test's processes to exit")


def _experiment(directory: Path, shader: str = "pulse", extra: str = "") -> Path:
    path = directory / f"{shader}.yaml"
    path.write_text(f"shader: {ROOT}/shaders/{shader}.glsl\n{TINY_EXPERIMENT}{extra}")
    return path


# ---------------------------------------------------------------- case 3: Ctrl-C in any phase

def _interrupt_at(start, phases: list[str], args, tmp_path) -> tuple[int, str, dict]:
    """Run clbl, pausing at each of ``phases`` in turn to send it Ctrl-C there."""
    marker = tmp_path / "paused"
    proc = start(*args, env={PAUSE_ENV: f"{','.join(phases)}:{marker}"})
    for phase in phases:
        wait_for(lambda: marker.exists() and marker.read_text() == phase or proc.poll() is not None,
              120, f"the run to reach {phase}")
        assert proc.poll() is None, proc.communicate()[1].decode()
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
    _, stderr = proc.communicate(timeout=120)
    out = Path(args[-1])
    return proc.returncode, stderr.decode(), json.loads((out / "metrics.json").read_text())


# phase -> what metrics.json then holds: a genome, training and held-out errors
SEARCH_PHASES = {
    "reference": (False, False, False),
    "ga": (True, False, False),  # the best so far, not evaluated: the command stops at once
    "screen": (True, False, False),
    "fit": (True, False, False),
    "evaluate": (True, False, False),
    "export": (True, True, True),
}


@pytest.mark.parametrize("phase", SEARCH_PHASES)
def test_ctrl_c_in_any_phase_of_search_writes_a_marked_result(clbl, tmp_path, phase):
    out = tmp_path / "out"
    # circles1: two candidates, four genomes, so the search screens before it fits
    code, stderr, metrics = _interrupt_at(
        clbl, [phase], ["search", "shaders/circles1.glsl", "--size", "32", "-o", out], tmp_path)
    assert code == EXIT_INTERRUPTED, stderr
    assert "Traceback" not in stderr and "interrupted during" in stderr
    assert metrics["interrupted"] is True and metrics["interrupted_in"] == [phase]
    genome, train, held = SEARCH_PHASES[phase]
    assert (metrics.get("genome") is not None, "rmse" in metrics, "rmse_heldout" in metrics) == (
        genome, train, held)
    if genome:
        assert set(metrics["coefficients"]) == {str(i) for i in metrics["chosen"]}
        assert (out / "bandlimited.glsl").exists()
    assert (out / "source" / "circles1.glsl").exists()


def test_ctrl_c_in_the_search_keeps_the_best_without_the_final_evaluation(clbl, tmp_path):
    """The first Ctrl-C in the search proper went on to evaluate the best so far on the full
    views (8-11 s at 64², minutes at 256²); it now stops there, with the best kept, checked
    at the fitting resolution and marked not evaluated."""
    out = tmp_path / "out"
    code, stderr, metrics = _interrupt_at(
        clbl, ["fit"], ["search", "shaders/pulse.glsl", "--size", "32", "-o", out], tmp_path)
    assert code == EXIT_INTERRUPTED and "Traceback" not in stderr
    assert "not evaluated" in stderr and "Ctrl-C again" not in stderr
    assert metrics["interrupted_in"] == ["fit"]
    assert metrics["genome"] and metrics["coefficients"] and "rmse" not in metrics
    assert (out / "bandlimited.glsl").exists()


@pytest.mark.parametrize("phase", ["export", "report"])
def test_ctrl_c_while_run_writes_its_outputs(clbl, tmp_path, phase):
    out = tmp_path / "out"
    code, stderr, metrics = _interrupt_at(
        clbl, [phase], ["run", _experiment(tmp_path), "-o", out], tmp_path)
    assert code == EXIT_INTERRUPTED and "Traceback" not in stderr, stderr
    assert metrics["interrupted"] is True and metrics["interrupted_in"] == [phase]
    assert "bl" in metrics["rmse"] and "bl" in metrics["rmse_heldout"]
    assert not (out / "index.html").exists()


def test_ctrl_c_while_opencl_renders_stops_the_command(clbl, tmp_path):
    """Once PoCL is up (its worker threads started) Ctrl-C still stops the command, in the
    middle of a long kernel: PoCL's LLVM took SIGINT over (Ctrl-C was ignored to the end) and
    the read of a render waited inside OpenCL (a 16,384-spp truth held it for minutes)."""
    out = tmp_path / "out"
    proc = clbl("render", "shaders/noise1.glsl", "--size", "256x256", "--truth-spp", "16384",
                "-o", out)
    wait_for(lambda: thread_count(proc.pid) > 2 or proc.poll() is not None, 120, "OpenCL to start")
    time.sleep(2.0)  # (building the kernels, then rendering)
    assert proc.poll() is None
    os.killpg(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)  # (the whole render takes many minutes)
    stderr = stderr.decode()
    assert proc.returncode == EXIT_INTERRUPTED, stderr
    assert "Traceback" not in stderr and "interrupted" in stderr
    assert json.loads((out / "metrics.json").read_text())["interrupted"] is True


@pytest.mark.parametrize("draw", range(3))
@pytest.mark.parametrize("command", INTERRUPTED_COMMANDS)
def test_ctrl_c_at_a_random_moment_after_opencl_is_up(clbl, tmp_path, command, draw):
    """Ctrl-C at a seeded random moment once PoCL is up (its threads started), in whatever
    the command is doing then: exit 130, one line saying so, a metrics.json marked
    "interrupted", never a traceback, an abort or a segfault (the exit ran LLVM's static
    destructors under PoCL's and Mesa's threads: 1 in 12 of these in demo)."""
    import random

    span = INTERRUPTED_COMMANDS[command][1]
    out = tmp_path / "out"
    proc = clbl(*interrupt_arguments(command, ROOT, tmp_path), "-o", out)
    wait_for(lambda: thread_count(proc.pid) > 2 or proc.poll() is not None, 120, "OpenCL to start")
    time.sleep(random.Random(f"{command}:{draw}").uniform(0.0, span))
    if proc.poll() is not None:  # (done before the moment came: nothing to interrupt)
        assert proc.returncode == 0, proc.communicate()[1].decode()
        return
    os.killpg(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    stderr = stderr.decode()
    assert "Traceback" not in stderr, stderr
    if proc.returncode == -signal.SIGINT:  # (during Python's own exit: every result written)
        assert "interrupted" not in stderr, stderr
        return
    if proc.returncode == 0:  # (the signal came after the last work, between poll and kill:
        # the whole result is written, and not marked)
        assert json.loads((out / "metrics.json").read_text())["interrupted"] is False, stderr
        return
    assert proc.returncode == EXIT_INTERRUPTED, stderr
    assert "interrupted" in stderr.splitlines()[-1], stderr
    assert json.loads((out / "metrics.json").read_text())["interrupted"] is True


def test_ctrl_c_before_a_command_writes_keeps_the_previous_results_or_marks_a_new_folder(
        clbl, tmp_path):
    """Ctrl-C before the command began writing: a folder holding an earlier result keeps it
    (its metrics.json was overwritten with a bare "interrupted" one); a new folder gets a
    marked metrics.json."""
    old = tmp_path / "old"
    old.mkdir()
    (old / "metrics.json").write_text('{"rmse": {"bl": 0.01}}')
    for out, keeps in ((old, True), (tmp_path / "new" / "out", False)):
        marker = tmp_path / "paused"
        marker.unlink(missing_ok=True)
        proc = clbl("render", "shaders/pulse.glsl", "--size", "32x32", "-o", out,
                    env={PAUSE_ENV: f"start:{marker}"})
        wait_for(lambda: marker.exists() or proc.poll() is not None, 120, "the start")
        os.killpg(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
        assert proc.returncode == EXIT_INTERRUPTED and "Traceback" not in stderr.decode()
        metrics = json.loads((out / "metrics.json").read_text())
        if keeps:
            assert metrics == {"rmse": {"bl": 0.01}}
            assert "holds the previous results" in stderr.decode()
        else:
            assert metrics == {"command": "render", "interrupted": True}


def test_a_run_into_the_folder_of_another_shows_none_of_its_files(clbl, tmp_path):
    """``clbl run a.yaml -o R`` (with the GLSL export) then ``clbl run b.yaml -o R`` (another
    shader, no export): b's report linked a's live viewer and showed a's exported image."""
    out = tmp_path / "R"
    first = clbl("run", _experiment(tmp_path, "brick"), "-o", out)
    assert first.wait(timeout=300) == 0, first.communicate()[1].decode()
    assert (out / "viewer.html").exists() and (out / "glsl").exists()
    (out / "notes.txt").write_text("mine")
    second = clbl("run", _experiment(tmp_path, "pulse", "output: {export_glsl: false}\n"),
                  "-o", out)
    assert second.wait(timeout=300) == 0, second.communicate()[1].decode()
    assert not (out / "viewer.html").exists() and not (out / "glsl").exists()
    assert [p.name for p in (out / "source").iterdir()] == ["pulse.glsl"]
    report = (out / "index.html").read_text()
    assert "viewer.html" not in report and "brick" not in report
    assert (out / "notes.txt").read_text() == "mine"  # a person's file stays


# ---------------------------------------------------------------- case 4: YAML alias bombs

LAUGHS = "".join(f"{a}: &{a} [{', '.join([f'*{p}'] * 9) if p else ', '.join(['lol'] * 9)}]\n"
                 for p, a in zip([""] + list("abcdefgh"), "abcdefghi"))
MERGES = "a: &a {" + ", ".join(f"x{i}: 1" for i in range(9)) + "}\n" + "".join(
    f"{a}: &{a} {{<<: [{', '.join([f'*{p}'] * 9)}]}}\n" for p, a in zip("abcdefg", "bcdefgh"))


@pytest.mark.parametrize("text, line, words", [
    (LAUGHS + "shader: *i\n", 6, ["f: YAML aliases", "alias bomb"]),
    (MERGES + "shader: x\n", 5, ["e: YAML aliases", "alias bomb"]),
    ("a: &a [1, *a]\nshader: x\n", 1, ["alias of itself"]),
    ("shader: " + "[" * 5000 + "]" * 5000 + "\n", 1, ["nested too deeply"]),
], ids=["billion-laughs", "merge-keys", "recursive", "deep"])
def test_alias_bombs_are_located_config_errors(tmp_path, text, line, words):
    path = tmp_path / "bomb.yaml"
    path.write_text(text)
    # refused before the aliases expand: a few thousand calls (a billion laughs would be 10^9)
    work, result = python_calls(
        lambda: CliRunner().invoke(main, ["run", str(path), "-o", str(tmp_path / "o")]))
    assert work < 1_000_000, work
    assert result.exit_code == EXIT_CONFIG, result.output
    assert result.output.startswith(f"error: {path}:{line}: ")
    assert all(word in result.output for word in words) and "Traceback" not in result.output


def test_a_long_list_without_aliases_is_refused_as_long_not_as_a_bomb(tmp_path):
    path = tmp_path / "long.yaml"
    path.write_text("shader: x\nscene:\n  list: [" + ", ".join(["1"] * 100_001) + "]\n")
    result = CliRunner().invoke(main, ["run", str(path), "-o", str(tmp_path / "o")])
    assert result.exit_code == EXIT_CONFIG
    assert result.output.startswith(f"error: {path}:3: scene.list: this holds more than 100000 "
                                    "values") and "alias bomb" not in result.output


def test_aliases_and_merge_keys_still_work(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text(f"shader: {ROOT}/shaders/pulse.glsl\n"
                    "scene: &s {size: 32}\nsearch: {<<: [{seed: 3}, {seed: 4, kernel: box}]}\n")
    config = load_experiment(path)
    assert (config.scene.size, config.search.seed, config.search.kernel) == (32, 3, "box")


# ---------------------------------------------------------------- case 5: self-contained results

@pytest.fixture(scope="module")
def search_result(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("search") / "pulse"
    cwd = os.getcwd()
    os.chdir(ROOT)  # the shader's path is relative to here, as a user would type it
    try:
        result = CliRunner().invoke(main, ["search", "shaders/pulse.glsl", "--size", "32",
                                           "-o", str(out)])
    finally:
        os.chdir(cwd)
    assert result.exit_code == 0, result.output
    return out


def _export(source: Path, out: Path):
    return CliRunner().invoke(main, ["export", str(source), "-o", str(out)])


def test_export_from_elsewhere_uses_the_results_own_shader(search_result, tmp_path,
                                                            monkeypatch):
    metrics = json.loads((search_result / "metrics.json").read_text())
    assert metrics["shader_copy"] == "source/pulse.glsl"
    assert len(metrics["shader_sha256"]) == 64
    monkeypatch.chdir(ROOT)
    here = _export(search_result, tmp_path / "here")
    assert here.exit_code == 0, here.output
    monkeypatch.chdir(tmp_path)  # the recorded shaders/pulse.glsl names another file here
    (tmp_path / "shaders").mkdir()
    (tmp_path / "shaders" / "pulse.glsl").write_text("float shade(vec2 uv) { return step(0.5, "
                                                     "fract(uv.s)) * fract(uv.t); }\n")
    there = _export(search_result, tmp_path / "there")
    assert there.exit_code == 0, there.output + there.stderr
    for name in ("shade_bl.glsl", "shadertoy.glsl"):
        assert (tmp_path / "here" / name).read_text() == (tmp_path / "there" / name).read_text()


def _tampered(search_result: Path, tmp_path: Path, edit) -> Path:
    copy = tmp_path / "result"
    shutil.copytree(search_result, copy)
    metrics = json.loads((copy / "metrics.json").read_text())
    edit(metrics, copy)
    (copy / "metrics.json").write_text(json.dumps(metrics))
    return copy


def _set(key, value):
    return lambda m, d: m.__setitem__(key, value)


def _coefficients(fn):
    def edit(m, d):
        site = str(m["chosen"][0])
        m["coefficients"][site] = fn(m["coefficients"][site])
    return edit


TAMPERED = {
    "unknown-id": (_set("chosen", [0, 99]), "chosen: no candidate node(s) [99]"),
    "id-as-string": (_set("chosen", ["0"]), "chosen: expected a list of node ids"),
    "bool-id": (_set("chosen", [True]), "chosen: expected a list of node ids"),
    "chosen-not-list": (_set("chosen", 3), "chosen: expected a list"),
    "repeated-id": (lambda m, d: m.__setitem__("chosen", m["chosen"] + m["chosen"][:1]),
                    "repeats a node id"),
    "coefficients-for-other-nodes": (lambda m, d: m.__setitem__("chosen", m["chosen"][1:]),
                                     "coefficients: given for nodes"),
    "too-few": (_coefficients(lambda c: c[:-1]), "width coefficients, got"),
    "too-many": (_coefficients(lambda c: c + [1.0]), "width coefficients, got"),
    "nan": (_coefficients(lambda c: [float("nan")] + c[1:]), "not a finite float32"),
    "inf": (_coefficients(lambda c: [float("inf")] + c[1:]), "not a finite float32"),
    # finite in the JSON's float64, infinite in the kernel's float32: it was exported
    "past-float32": (_coefficients(lambda c: [1e308] + c[1:]), "not a finite float32"),
    # an older result (no copy) naming a file that is no shader: its first line was echoed
    "no-copy-not-a-shader": (lambda m, d: (m.pop("shader_copy"), m.pop("shader_sha256"),
                                           m.__setitem__("shader", str(d / "secret.txt")),
                                           (d / "secret.txt").write_text("TOKEN=hunter2\n")),
                             "is not one clbl reads"),
    "string": (_coefficients(lambda c: ["1"] + c[1:]), "expected a list of numbers"),
    "not-an-object": (_set("coefficients", [1, 2]), "coefficients: expected an object"),
    "bad-key": (lambda m, d: m["coefficients"].__setitem__("x", [1.0]), "is not a node id"),
    "kernel": (_set("kernel", "gaussian"), "kernel: unknown 'gaussian'"),
    "edited-copy": (lambda m, d: (d / "source" / "pulse.glsl").write_text(
        "float shade(vec2 uv) { return fract(uv.s); }\n"), "does not match"),
    "bad-hash": (_set("shader_sha256", "0" * 64), "does not match"),
    "escaping-copy": (_set("shader_copy", "../../../etc/passwd"), "not a file inside"),
    "no-copy-file": (lambda m, d: (d / "source" / "pulse.glsl").unlink(), "not a file inside"),
    "not-json": (lambda m, d: None, "not valid JSON"),
    "not-an-object-file": (lambda m, d: None, "expected a JSON object"),
}


@pytest.mark.parametrize("case", TAMPERED)
def test_tampered_results_are_refused_in_one_line(search_result, tmp_path, case):
    edit, words = TAMPERED[case]
    copy = _tampered(search_result, tmp_path, edit)
    if case == "not-json":
        (copy / "metrics.json").write_text('{"chosen": [0,')
    if case == "not-an-object-file":
        (copy / "metrics.json").write_text("[1, 2]")
    result = _export(copy, tmp_path / "out")
    assert result.exit_code == EXIT_CONFIG, result.output
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: ")
    assert words in result.stderr and "Traceback" not in result.stderr
    assert "hunter2" not in result.stderr
    assert not (tmp_path / "out").exists()


def test_old_results_without_a_copy(search_result, tmp_path, monkeypatch):
    def old(m, d):  # as clbl search wrote it: the path as typed, no copy
        del m["shader_copy"], m["shader_sha256"]
        m["shader"] = "shaders/pulse.glsl"
        shutil.rmtree(d / "source")
    copy = _tampered(search_result, tmp_path, old)
    monkeypatch.chdir(ROOT)  # where the search ran: the recorded path still resolves
    result = _export(copy, tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert "no copy of its shader" in result.stderr and "shaders/pulse.glsl" in result.stderr
    monkeypatch.chdir(tmp_path)  # elsewhere it does not
    result = _export(copy, tmp_path / "out2")
    assert result.exit_code == EXIT_CONFIG
    assert "no copy of its shader" in result.stderr and "where the run started" in result.stderr
    assert result.stderr.count("\n") == 1


def test_bandlimit_and_run_results_carry_their_shader(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    runner = CliRunner()
    bl = tmp_path / "bl"
    result = runner.invoke(main, ["bandlimit", "shaders/pulse.glsl", "--kernel", "box",
                                  "--size", "32x32", "-o", str(bl)])
    assert result.exit_code == 0, result.output
    run = tmp_path / "run"
    result = runner.invoke(main, ["run", str(_experiment(tmp_path)), "-o", str(run)])
    assert result.exit_code == 0, result.output
    monkeypatch.chdir(tmp_path)
    for out in (bl, run):
        metrics = json.loads((out / "metrics.json").read_text())
        copy = (out / metrics["shader_copy"]).read_bytes()
        assert copy == (ROOT / "shaders" / "pulse.glsl").read_bytes()
        result = _export(out, tmp_path / f"{out.name}-glsl")
        assert result.exit_code == 0, result.output


def test_a_result_interrupted_before_any_genome_cannot_be_exported(search_result, tmp_path):
    copy = _tampered(search_result, tmp_path, lambda m, d: m.update(
        interrupted=True, genome=None, chosen=[], coefficients={}))
    result = _export(copy, tmp_path / "out")
    assert result.exit_code == EXIT_CONFIG and "nothing to export" in result.stderr


# ---------------------------------------------------------------- case 7: sweeps

def _sweep_file(tmp_path: Path, shaders, name="tiny", workers=1) -> Path:
    files = [_experiment(tmp_path, s) for s in shaders]
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"name: {name}\nexperiments: [{', '.join(map(str, files))}]\n"
                     f"workers: {workers}\n")
    return sweep


def _running(out: Path) -> list[str]:
    jobs = out / "jobs"
    return [p.name for p in jobs.iterdir() if ".tmp-" in p.name] if jobs.is_dir() else []


def test_sigkill_of_a_sweep_leaves_no_process_behind(clbl, tmp_path):
    out = tmp_path / "out"
    proc = clbl("sweep", _sweep_file(tmp_path, ["pulse", "ridges"], workers=2), "-o", out)
    wait_for(lambda: _running(out), 60, "a job to start")
    os.kill(proc.pid, signal.SIGKILL)  # the sweep alone, as the OOM killer would
    proc.communicate(timeout=10)
    # its pool workers and multiprocessing's resource tracker must go with it
    wait_for(lambda: not group_alive(proc.pid), 15, "the sweep's workers to die with it")


def test_ctrl_c_of_a_sweep_keeps_finished_jobs_and_marks_the_running_one(clbl, tmp_path):
    out = tmp_path / "out"
    proc = clbl("sweep", _sweep_file(tmp_path, ["pulse", "ridges", "checker", "step"]),
                "-o", out)
    wait_for(lambda: (out / "jobs" / "pulse" / "DONE").exists() and _running(out), 120,
          "one finished job and a running one")
    os.killpg(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    stderr = stderr.decode()
    assert proc.returncode == EXIT_INTERRUPTED, stderr
    assert "Traceback" not in stderr and "InvalidStateError" not in stderr
    assert "interrupted: 1 job(s) finished and kept, 1 stopped while running (ridges)" in stderr
    saved = json.loads((out / "sweep.json").read_text())
    statuses = {job["job_id"]: job["status"] for job in saved["jobs"]}
    assert statuses == {"pulse": "done", "ridges": "interrupted", "checker": "cancelled",
                        "step": "cancelled"}
    assert (out / "jobs" / "pulse" / "DONE").exists()
    wait_for(lambda: not group_alive(proc.pid), 15, "the sweep's workers to exit")


def test_sweep_json_is_written_at_start_and_end_with_an_event_per_job(tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(TESTS),
                                                      os.environ.get("PYTHONPATH", "")]))
    writes = []
    real = SweepSummary.write
    monkeypatch.setattr(SweepSummary, "write", lambda self: (writes.append(1), real(self)))
    run_sweep(sweep_jobs.jobs(6), tmp_path, sweep_jobs.JOB_FN, progress=False)
    assert len(writes) == 2
    events = [json.loads(line) for line in (tmp_path / EVENTS_FILE).read_text().splitlines()]
    assert sorted(e["job_id"] for e in events) == [f"j{i:03d}" for i in range(6)]
    assert {e["status"] for e in events} == {"done"}
    # run again: its sweep.json holds what the file held, so the file starts over (it grew
    # by a line a job with every resumed run)
    run_sweep(sweep_jobs.jobs(7), tmp_path, sweep_jobs.JOB_FN, progress=False)
    events = [json.loads(line) for line in (tmp_path / EVENTS_FILE).read_text().splitlines()]
    assert [e["job_id"] for e in events] == ["j006"]


def test_absurd_grids_are_refused_with_their_count(tmp_path):
    sweep = tmp_path / "big.yaml"
    grid = "".join(f"  {key}: [{', '.join(map(str, range(2, 12)))}]\n" for key in (
        "search.seed", "protocol.spp_baseline", "scene.texture_scale"))
    sweep.write_text(f"name: big\nexperiments: [{_experiment(tmp_path)}, "
                     f"{_experiment(tmp_path, 'ridges')}]\ngrid:\n{grid}"
                     "  scene.size: [16, 32, 64, 128, 256]\n  search.kernel: [box, tent]\n")
    # refused by its count, before any job is made
    work, result = python_calls(
        lambda: CliRunner().invoke(main, ["sweep", str(sweep), "-o", str(tmp_path / "o")]))
    assert work < 1_000_000, work
    assert result.exit_code == EXIT_CONFIG, result.output
    assert f"error: {sweep}:3: grid: the sweep has 20000 jobs (2 experiment files x 10 " in (
        result.output)
    assert "at most 10000" in result.output and not (tmp_path / "o").exists()


def test_changed_config_and_lock_are_one_line_errors(tmp_path):
    sweep = _sweep_file(tmp_path, ["pulse"])
    out = tmp_path / "out"
    job = out / "jobs" / "pulse"
    job.mkdir(parents=True)  # a job finished with another config
    (job / "config.json").write_text('{"other": true}\n')
    (job / "result.json").write_text("{}\n")
    (job / "DONE").write_text("")
    runner = CliRunner()
    result = runner.invoke(main, ["sweep", str(sweep), "-o", str(out)])
    assert result.exit_code == EXIT_CONFIG, result.output
    assert result.stderr.startswith("error: job 'pulse' finished in") and "--rerun-changed" in (
        result.stderr)
    assert result.stderr.count("\n") == 1
    with open(out / ".sweep.lock", "a") as lock:  # as a sweep running there holds it
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        result = runner.invoke(main, ["sweep", str(sweep), "-o", str(out), "--rerun-changed"])
    assert result.exit_code == EXIT_CONFIG, result.output
    assert result.stderr.startswith("error: another sweep is running in")
    assert result.stderr.count("\n") == 1


@pytest.mark.parametrize("kind, name", [("experiment", "../../x"), ("experiment", "/tmp/x"),
                                        ("sweep", "../up"), ("sweep", "a/../../b")])
def test_names_cannot_leave_the_output_directory(tmp_path, kind, name):
    if kind == "experiment":
        path = tmp_path / "e.yaml"
        path.write_text(f"shader: {ROOT}/shaders/pulse.glsl\nname: {name}\n")
        line = 2
    else:
        path = tmp_path / "s.yaml"
        path.write_text(f"experiments: [{_experiment(tmp_path)}]\nname: {name}\n")
        line = 2
    result = CliRunner().invoke(main, ["run", str(path)])
    assert result.exit_code == EXIT_CONFIG, result.output
    assert result.output.startswith(f"error: {path}:{line}: name: name must be a relative name")


@pytest.mark.parametrize("command", ["render", "bandlimit"])
def test_ctrl_c_in_render_and_bandlimit_marks_the_result(tmp_path, monkeypatch, command):
    # these commands write their result at the end: a Ctrl-C before then leaves a
    # metrics.json marked interrupted, one line, exit 130 (it was click's "Aborted!", exit 1)
    import clbl.api
    import clbl.protocol

    def stop(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(clbl.protocol, "evaluate", stop)
    monkeypatch.setattr(clbl.api, "_evaluate", stop)  # (clbl render's, through the API)
    out = tmp_path / "out"
    result = CliRunner().invoke(
        main, [command, "shaders/pulse.glsl", "--size", "16x16", "-o", str(out)])
    assert result.exit_code == 130, result.output
    assert "Traceback" not in result.stderr and "Aborted" not in result.stderr
    assert result.stderr.strip().startswith("interrupted: clbl " + command)
    marked = json.loads((out / "metrics.json").read_text())
    assert marked["interrupted"] is True and marked["command"] == command


def test_a_final_evaluation_too_large_for_memory_is_refused_before_the_search(tmp_path):
    """size 4096 with a 2^20-spp truth (both in range) searched for 30-45 s before the final
    evaluation was refused for memory, leaving source/ and log.jsonl behind."""
    path = tmp_path / "big.yaml"
    path.write_text(f"shader: {ROOT}/shaders/pulse.glsl\nscene:\n  size: 4096\nprotocol:\n"
                    "  spp_truth: 1048576\nsearch:\n  preset: quick\n")
    out = tmp_path / "o"
    result = CliRunner().invoke(main, ["run", str(path), "-o", str(out)])
    assert result.exit_code == EXIT_CONFIG, result.output
    assert "would need about" in result.output and "the limit is" in result.output
    assert not (out / "log.jsonl").exists() and not (out / "source").exists()
