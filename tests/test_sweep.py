"""Sweep runner: skip, retry, crash safety under SIGKILL and Ctrl-C, dead workers, and Dask.

Every run must leave job directories byte-identical to one uninterrupted local run. Processes
started here are stopped here; the network is 127.0.0.1 only, and every wait is bounded.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import sweep_jobs

from clbl.experiments.sweep import MAX_WORKER_CRASHES, collect, run_sweep
from clbl.experiments.sweep_pool import blame
from clbl.testing.tools import as_from_a_terminal, group_alive, wait_for

TESTS = Path(__file__).resolve().parent
JOB = sweep_jobs.JOB_FN
ALL_IDS = [job_id for job_id, _ in sweep_jobs.jobs()]


def _require_distributed():
    if os.environ.get("CI", "").lower() == "true":
        import distributed  # part of the test extra: in CI its absence is a failure, not a skip

        return distributed
    return pytest.importorskip("distributed")


def _tree(out: Path) -> dict[str, bytes]:
    """Every file under OUT/jobs (debris included), by relative path."""
    jobs = out / "jobs"
    return {str(p.relative_to(jobs)): p.read_bytes() for p in sorted(jobs.rglob("*")) if p.is_file()}


def _done_ids(out: Path) -> set[str]:
    return {p.parent.name for p in (out / "jobs").glob("*/DONE")}


@pytest.fixture
def job_env(tmp_path, monkeypatch):
    """Children import sweep_jobs and count executions in a file; returns the counts."""
    counter = tmp_path / "counter.txt"
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")]))
    monkeypatch.setenv(sweep_jobs.COUNTER_ENV, str(counter))
    return lambda: sorted(int(x) for x in counter.read_text().split()) if counter.exists() else []


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict[str, bytes]:
    out = tmp_path_factory.mktemp("reference")
    summary = run_sweep(sweep_jobs.jobs(), out, JOB, progress=False)
    assert summary.done == 8
    return _tree(out)


def test_local_sweep_then_rerun_skips_everything(tmp_path, job_env, reference):
    summary = run_sweep(sweep_jobs.jobs(), tmp_path, JOB, progress=True)
    assert (summary.done, summary.skipped, summary.failed) == (8, 0, 0)
    assert _tree(tmp_path) == reference
    assert collect(tmp_path) == summary.results
    assert collect(tmp_path)["j003"] == {"x": 3, "sum": 704, "mean": 704 / 12, "max": 154}
    mtimes = {p: p.stat().st_mtime_ns for p in (tmp_path / "jobs").rglob("*")}

    again = run_sweep(sweep_jobs.jobs(), tmp_path, JOB, progress=False)
    assert (again.done, again.skipped) == (0, 8)
    assert again.results == summary.results
    assert job_env() == list(range(8))  # nothing ran twice
    assert {p: p.stat().st_mtime_ns for p in (tmp_path / "jobs").rglob("*")} == mtimes
    saved = json.loads((tmp_path / "sweep.json").read_text())
    assert saved["counts"]["skipped"] == 8 and [j["job_id"] for j in saved["jobs"]] == ALL_IDS


def test_failed_job_is_recorded_and_retried(tmp_path, job_env, monkeypatch):
    monkeypatch.setenv(sweep_jobs.BREAK_ENV, "1")
    jobs = sweep_jobs.jobs(fail=(3,))
    summary = run_sweep(jobs, tmp_path, JOB, progress=False)
    assert (summary.done, summary.failed) == (7, 1)
    failed = json.loads((tmp_path / "jobs/j003/FAILED.json").read_text())
    assert failed["type"] == "builtins.ValueError" and failed["message"] == "job x=3 broke on purpose"
    assert "fast_job" in failed["traceback"] and summary.jobs["j003"].error == {
        k: failed[k] for k in ("type", "message", "traceback")}
    assert not (tmp_path / "jobs/j003/DONE").exists()
    assert (tmp_path / "jobs/j003/values.txt").exists()  # partial outputs kept for inspection
    assert sorted(collect(tmp_path)) == [i for i in ALL_IDS if i != "j003"]

    kept = run_sweep(jobs, tmp_path, JOB, progress=False, retry_failed=False)
    assert (kept.skipped, kept.failed, kept.done) == (7, 1, 0)
    assert kept.jobs["j003"].error["message"] == "job x=3 broke on purpose"

    monkeypatch.delenv(sweep_jobs.BREAK_ENV)
    retried = run_sweep(jobs, tmp_path, JOB, progress=False)
    assert (retried.done, retried.skipped, retried.failed) == (1, 7, 0)
    assert not (tmp_path / "jobs/j003/FAILED.json").exists()
    assert job_env() == sorted([*range(8), 3])


def _reference_for(reference: dict[str, bytes], job_ids) -> dict[str, bytes]:
    return {k: v for k, v in reference.items() if k.split("/")[0] in job_ids}


DEATHS = {"segv": ("killed by SIGSEGV", -signal.SIGSEGV), "crash": ("exit code 3", 3),
          "sigterm": ("exit status unknown", None)}


@pytest.mark.parametrize("workers, how", [(1, "segv"), (2, "segv"), (2, "crash"), (1, "sigterm")])
def test_dead_worker_fails_only_its_job(tmp_path, job_env, monkeypatch, reference, workers, how):
    """A job that kills its worker fails after two pool crashes; the others are not charged."""
    monkeypatch.setenv(sweep_jobs.BREAK_ENV, how)
    jobs = sweep_jobs.jobs(5, fail=(2,))
    summary = run_sweep(jobs, tmp_path, JOB, workers=workers, progress=True)
    assert (summary.done, summary.failed) == (4, 1)
    failed = json.loads((tmp_path / "jobs/j002/FAILED.json").read_text())
    assert failed["type"] == "clbl.experiments.sweep_pool.WorkerDied"
    words, code = DEATHS[how]
    assert failed["message"].startswith("worker process died while running job j002")
    assert failed["message"].count(words) == 2
    assert (failed["crashes"], failed["exitcodes"]) == (MAX_WORKER_CRASHES, [code, code])
    assert summary.jobs["j002"].error == {k: v for k, v in failed.items() if k != "job_id"}
    assert (tmp_path / "jobs/j002/values.txt").exists()  # partial outputs kept for inspection
    assert not (tmp_path / "jobs/j002/DONE").exists()
    others = [i for i in ALL_IDS[:5] if i != "j002"]
    assert {k: v for k, v in _tree(tmp_path).items() if not k.startswith("j002/")} == \
        _reference_for(reference, others)  # no debris, and byte for byte as without the crash
    counts = job_env()
    assert counts.count(2) == MAX_WORKER_CRASHES and set(counts) == set(range(5))
    if workers == 1:  # queued jobs never started in a pool that broke: nothing else ran twice
        assert counts == [0, 1, 2, 2, 3, 4]
    saved = json.loads((tmp_path / "sweep.json").read_text())
    assert saved["counts"] == {"done": 4, "skipped": 0, "failed": 1, "interrupted": 0,
                               "cancelled": 0, "pending": 0}
    assert {j["job_id"]: j["status"] for j in saved["jobs"]} == {
        i: "failed" if i == "j002" else "done" for i in ALL_IDS[:5]}

    monkeypatch.delenv(sweep_jobs.BREAK_ENV)
    retried = run_sweep(jobs, tmp_path, JOB, workers=workers, progress=False)
    assert (retried.done, retried.skipped, retried.failed) == (1, 4, 0)
    assert not (tmp_path / "jobs/j002/FAILED.json").exists()
    assert sorted(collect(tmp_path)) == ALL_IDS[:5]


@pytest.mark.parametrize("workers", [1, 2])
def test_job_that_crashes_once_is_run_again(tmp_path, job_env, monkeypatch, reference, workers):
    monkeypatch.setenv(sweep_jobs.BREAK_ENV, "crash-once")
    monkeypatch.setenv(sweep_jobs.ONCE_ENV, str(tmp_path / "crashed"))
    out = tmp_path / "out"
    summary = run_sweep(sweep_jobs.jobs(5, fail=(2,)), out, JOB, workers=workers, progress=False)
    assert (summary.done, summary.failed) == (5, 0)
    assert (tmp_path / "crashed").exists()
    assert job_env().count(2) == 2
    assert collect(out) == {i: json.loads(reference[f"{i}/result.json"]) for i in ALL_IDS[:5]}
    tree = {k: v for k, v in _tree(out).items() if k != "j002/config.json"}  # it says "fail"
    assert tree == {k: v for k, v in _reference_for(reference, ALL_IDS[:5]).items()
                    if k != "j002/config.json"}
    assert json.loads((out / "sweep.json").read_text())["counts"]["done"] == 5


def test_done_job_whose_worker_died_is_not_run_again(tmp_path, job_env, monkeypatch, reference):
    monkeypatch.setenv(sweep_jobs.BREAK_ENV, "die-after-done")
    summary = run_sweep(sweep_jobs.jobs(5, fail=(2,)), tmp_path, JOB, workers=1, progress=False)
    assert (summary.done, summary.failed) == (5, 0)
    assert job_env() == [0, 1, 2, 3, 4]  # j002 committed DONE: its lost result is read from disk
    expected = {i: json.loads(reference[f"{i}/result.json"]) for i in ALL_IDS[:5]}
    assert summary.results == collect(tmp_path) == expected


def test_worker_killed_mid_commit_leaves_no_debris(tmp_path, job_env, monkeypatch, reference):
    """The directory a commit moved aside goes with the run that moved it, even when its
    worker dies before removing it (a pool crash SIGTERMs the workers that are committing)."""
    monkeypatch.setenv(sweep_jobs.BREAK_ENV, "die-mid-commit")
    summary = run_sweep(sweep_jobs.jobs(5, fail=(2,)), tmp_path, JOB, workers=2, progress=False)
    assert (summary.done, summary.failed) == (4, 1)
    tree = _tree(tmp_path)
    assert not [name for name in tree if name.startswith(".")]
    others = [i for i in ALL_IDS[:5] if i != "j002"]
    assert {k: v for k, v in tree.items() if not k.startswith("j002/")} == \
        _reference_for(reference, others)


def test_blame_charges_the_worker_that_died_else_every_running_job():
    term = -signal.SIGTERM  # how the pool stops the other workers of a broken pool
    running, lost = {"a": {10}, "b": {11}}, ["a", "b", "c"]
    assert blame(running, {10: -signal.SIGSEGV, 11: term}, lost) == {"a"}
    assert blame(running, {10: term, 11: term, 12: -9}, lost) == {"a", "b"}  # 12 was idle
    assert blame({}, {10: term, 11: 0}, ["a", "b"]) == {"a", "b"}  # died between jobs


def test_uncommitted_dirs_are_not_finished_and_are_replaced(tmp_path, reference):
    (tmp_path / "jobs/j001").mkdir(parents=True)  # killed between commit and the DONE marker
    (tmp_path / "jobs/j001/result.json").write_text('{"bogus": true}\n')
    (tmp_path / "jobs/.j002.tmp-abc").mkdir()  # killed mid-job
    assert collect(tmp_path) == {}
    run_sweep(sweep_jobs.jobs(), tmp_path, JOB, progress=False)
    assert _tree(tmp_path) == reference


def test_changed_configs_are_rerun_only_when_asked(tmp_path):
    run_sweep(sweep_jobs.jobs(3), tmp_path, JOB, progress=False)
    before = _tree(tmp_path)
    changed = dict(sweep_jobs.jobs(3))
    changed["j001"] = {**changed["j001"], "x": changed["j001"]["x"] + 1}
    with pytest.raises(ValueError, match="rerun-changed"):
        run_sweep(changed, tmp_path, JOB, progress=False)
    assert _tree(tmp_path) == before  # the refusal touched nothing
    summary = run_sweep(changed, tmp_path, JOB, progress=False, rerun_changed=True)
    assert (summary.done, summary.skipped) == (1, 2)
    results = collect(tmp_path)
    assert set(results) == {"j000", "j001", "j002"}
    assert json.loads((tmp_path / "jobs/j001/config.json").read_text()) == changed["j001"]
    after = _tree(tmp_path)
    assert {k: v for k, v in after.items() if "j001" not in k} == {
        k: v for k, v in before.items() if "j001" not in k}


def test_bad_input_is_refused(tmp_path):
    run_sweep(sweep_jobs.jobs(1), tmp_path, JOB, progress=False)
    with pytest.raises(ValueError, match="different config"):
        run_sweep([("j000", {"x": 5, "n": 12})], tmp_path, JOB, progress=False)
    for jobs in ([("../up", {})], [(".hidden", {})], [("a", {}), ("a", {})], [("a", {"f": len})]):
        with pytest.raises(ValueError):
            run_sweep(jobs, tmp_path, JOB, progress=False)
    with pytest.raises(ValueError, match="module:function"):
        run_sweep(sweep_jobs.jobs(1), tmp_path, "sweep_jobs.fast_job", progress=False)


def _start_sweep(out: Path, sleep: float) -> subprocess.Popen:
    code = ("import sys, sweep_jobs; from clbl.experiments.sweep import run_sweep; "
            "run_sweep(sweep_jobs.jobs(), sys.argv[1], sweep_jobs.JOB_FN, workers=2, progress=False)")
    env = {**os.environ, sweep_jobs.SLEEP_ENV: str(sleep)}
    env.pop(sweep_jobs.COUNTER_ENV)
    return subprocess.Popen([sys.executable, "-c", code, str(out)], env=env,
                            start_new_session=True, stderr=subprocess.PIPE,
                            preexec_fn=as_from_a_terminal)


def _kill_group(proc: subprocess.Popen) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    wait_for(lambda: not group_alive(proc.pid), 10, "killed processes to exit")


def _interrupt(out: Path, sig: int) -> tuple[set[str], int, bytes]:
    """Run the sweep in its own process group, send ``sig`` to the group partway."""
    proc = _start_sweep(out, sleep=0.4)
    try:
        wait_for(lambda: len(_done_ids(out)) >= 2, 60, "two finished jobs")
        assert proc.poll() is None
        os.killpg(proc.pid, sig)
        _, stderr = proc.communicate(timeout=30)
        wait_for(lambda: not group_alive(proc.pid), 30, "the sweep's processes to exit")
    finally:
        if proc.poll() is None or group_alive(proc.pid):
            _kill_group(proc)
        proc.stderr.close()
    done = _done_ids(out)
    assert 2 <= len(done) < 8
    assert set(collect(out)) == done
    return done, proc.returncode, stderr


def _resume_matches(out: Path, done: set[str], counts, reference) -> None:
    summary = run_sweep(sweep_jobs.jobs(), out, JOB, progress=False)
    assert (summary.skipped, summary.done) == (len(done), 8 - len(done))
    assert not [p for p in (out / "jobs").iterdir() if p.name.startswith(".")]
    assert _tree(out) == reference  # each job once, byte for byte as uninterrupted
    assert counts() == sorted(int(i[1:]) for i in set(ALL_IDS) - done)


def test_sigkill_mid_sweep_then_resume(tmp_path, job_env, reference):
    done, returncode, _ = _interrupt(tmp_path, signal.SIGKILL)
    assert returncode == -signal.SIGKILL
    todo = sorted(set(ALL_IDS) - done)
    (tmp_path / "jobs" / todo[0]).mkdir(exist_ok=True)  # as if killed before DONE was written
    (tmp_path / "jobs" / todo[0] / "result.json").write_text('{"bogus": true}\n')
    assert set(collect(tmp_path)) == done
    _resume_matches(tmp_path, done, job_env, reference)


def test_ctrl_c_cancels_pending_and_keeps_finished(tmp_path, job_env, reference):
    done, returncode, stderr = _interrupt(tmp_path, signal.SIGINT)
    assert returncode == -signal.SIGINT and stderr.rstrip().endswith(b"KeyboardInterrupt")
    saved = {j["job_id"]: j["status"] for j in json.loads((tmp_path / "sweep.json").read_text())["jobs"]}
    assert {i for i, s in saved.items() if s == "done"} == done
    stopped = {i for i, s in saved.items() if s in ("interrupted", "cancelled")}  # begun or not
    assert stopped == set(ALL_IDS) - done
    _resume_matches(tmp_path, done, job_env, reference)


def test_dask_local_cluster_matches_local_run(tmp_path, job_env, reference):
    distributed = _require_distributed()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        summary = run_sweep(sweep_jobs.jobs(), tmp_path / "a", JOB, scheduler=cluster, progress=False)
        with distributed.Client(cluster, set_as_default=False) as client:
            run_sweep(sweep_jobs.jobs(), tmp_path / "b", JOB, scheduler=client, progress=False)
            assert client.status == "running"  # a client we were given stays open
    assert summary.done == 8
    assert _tree(tmp_path / "a") == _tree(tmp_path / "b") == reference


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _port_open(port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(0.5)
        return s.connect_ex(("127.0.0.1", port)) == 0


def _stop(proc: subprocess.Popen) -> None:
    """SIGTERM for a clean shutdown; SIGKILL for whatever of its group is left after 15 s."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=15)
        wait_for(lambda: not group_alive(proc.pid), 15, "the group to exit")
    except (subprocess.TimeoutExpired, TimeoutError):
        _kill_group(proc)


@pytest.fixture
def dask_cli(tmp_path, job_env):
    """A ``dask scheduler`` and a one-process ``dask worker`` on 127.0.0.1; yields the address."""
    distributed = _require_distributed()
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [str(Path(sys.executable).with_name("dask"))]
    if not Path(dask[0]).exists():
        dask = [sys.executable, "-m", "dask"]
    commands = [
        [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
        [*dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--host", "127.0.0.1",
         "--no-dashboard", "--death-timeout", "60"],
    ]
    procs = []
    try:
        for command in commands:
            with open(tmp_path / f"{command[len(dask)]}.log", "wb") as log:
                procs.append(subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                              start_new_session=True))
            if len(procs) == 1:
                wait_for(lambda: _port_open(port) or procs[0].poll() is not None, 60, "the scheduler")
                assert procs[0].poll() is None, (tmp_path / "scheduler.log").read_text()
        with distributed.Client(address, timeout=30, set_as_default=False) as client:
            client.wait_for_workers(1, timeout=60)
        yield address
    finally:
        for proc in reversed(procs):
            _stop(proc)


def test_dask_cli_cluster_matches_local_run(tmp_path, dask_cli, reference):
    summary = run_sweep(sweep_jobs.jobs(), tmp_path / "out", JOB, scheduler=dask_cli, progress=False)
    assert (summary.done, summary.failed) == (8, 0)
    assert _tree(tmp_path / "out") == reference


@pytest.mark.parametrize("address", ["notaurl", "", "tcp://", "tcp://host", "127.0.0.1:99999",
                                     "http://127.0.0.1:8786", "tcp://a b:1"])
def test_a_scheduler_address_of_another_form_is_refused_at_once(tmp_path, address):
    """Dask's own error for these was a traceback, then a minute's hang in its clean-up."""
    from clbl.experiments.sweep import SweepError

    with pytest.raises(SweepError, match="is no Dask scheduler address: write tcp://HOST:PORT"):
        run_sweep(sweep_jobs.jobs(1), tmp_path / "out", JOB, scheduler=address, progress=False)


def test_the_cli_refuses_a_bad_scheduler_address_before_it_makes_the_folder(tmp_path):
    from click.testing import CliRunner

    from clbl.cli import EXIT_CONFIG, main

    sweep = tmp_path / "s.yaml"
    experiment = tmp_path / "e.yaml"
    experiment.write_text(f"shader: {TESTS.parent}/shaders/pulse.glsl\n")
    sweep.write_text(f"name: s\nexperiments: [{experiment}]\n")
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["sweep", str(sweep), "--scheduler", "notaurl",
                                       "-o", str(out)])
    assert result.exit_code == EXIT_CONFIG, result.output
    assert "is no Dask scheduler address" in result.output and not out.exists()


def test_a_server_that_is_no_dask_scheduler_is_an_error_not_a_hang(tmp_path, monkeypatch):
    """A web server on the port kept the sweep waiting for ever (over 100 s, no error)."""
    import http.server
    import threading

    from clbl.experiments import sweep_pool
    from clbl.experiments.sweep import SweepError

    monkeypatch.setattr(sweep_pool, "CONNECT_TIMEOUT_S", 2.0)
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    server.daemon_threads = True  # (Dask's connection stays open, waiting)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with pytest.raises(SweepError, match="no Dask scheduler (answered )?at"):
            run_sweep(sweep_jobs.jobs(1), tmp_path / "out", JOB,
                      scheduler=f"tcp://127.0.0.1:{server.server_port}", progress=False)
    finally:
        server.shutdown()


GARBAGE_HOST = """
import socket, sys, threading
sys.path.insert(0, {tests!r})
import sweep_jobs
from clbl.experiments import sweep_pool
from clbl.experiments.sweep import SweepError, run_sweep

server = socket.socket()
server.bind(("127.0.0.1", 0))
server.listen(8)

def answer():  # every connection gets bytes no Dask peer would send
    while True:
        peer, _ = server.accept()
        peer.sendall(bytes(range(256)) * 16 + b"\\xff" * 4096)
        peer.close()

threading.Thread(target=answer, daemon=True).start()
sweep_pool.CONNECT_TIMEOUT_S = 5.0
try:
    run_sweep(sweep_jobs.jobs(1), {out!r}, sweep_jobs.JOB_FN,
              scheduler="tcp://127.0.0.1:%d" % server.getsockname()[1], progress=False)
except SweepError as exc:
    print("refused:", exc)
"""


def test_a_host_that_answers_garbage_is_refused_and_leaves_nothing_behind(tmp_path):
    """Bytes that no Dask peer sends (Dask once tried to allocate 3 EiB from such a length
    header) are refused with one line, and no half-made Dask client is left to hang the
    process's exit and print a traceback."""
    done = subprocess.run([sys.executable, "-c", GARBAGE_HOST.format(
        tests=str(TESTS), out=str(tmp_path / "out"))], capture_output=True, text=True,
        timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("refused: no Dask scheduler at tcp://127.0.0.1:"), (
        done.stdout + done.stderr)  # (it failed at once: no "within 30 s")
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr, done.stderr


def test_a_dask_worker_is_not_taken_for_the_scheduler(tmp_path, dask_cli, monkeypatch):
    """A worker's address (a Dask peer, not a scheduler) is refused and says what it is."""
    from distributed import Client

    from clbl.experiments.sweep import SweepError

    with Client(dask_cli, set_as_default=False) as client:
        worker = next(iter(client.scheduler_info()["workers"]))
    with pytest.raises(SweepError, match="the server there is a Dask Worker, not a scheduler"):
        run_sweep(sweep_jobs.jobs(1), tmp_path / "out", JOB, scheduler=worker, progress=False)
