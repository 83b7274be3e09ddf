"""Fuzz the shader front end (parse + type check + elaborate), and the whole pipeline.

    python bench/fuzz.py [--cases N] [--seed S] [--json PATH]
    python bench/fuzz.py --pipeline N [--workers W] [--seed S]   # bandlimit, search, export

Feeds ``clbl.shader.from_source`` the three kinds of generated input of
:mod:`clbl.testing.fuzz`, in turn, drawn with a seeded :class:`random.Random`
(no hypothesis, so a run is reproducible from its seed alone):

* ``mutate``  -- the shaders in ``shaders/`` plus a few inline valid ones,
  with characters or tokens deleted, inserted, duplicated, swapped or
  replaced, lines spliced in from other shaders, and keywords, operators and
  extreme literals inserted;
* ``tokens``  -- random streams of the language's tokens and some junk, bare,
  before an entry function or inside one;
* ``grammar`` -- random, syntactically plausible programs (random types,
  operators, builtins, loops, swizzles and extreme literals) that reach the
  type checker and the elaborator.

``--pipeline N`` instead takes N generated programs that pass the front end through
band-limiting (replace-all, dataflow widths on even cases and gradient widths on odd ones),
``search --preset quick`` at 32x32 and the validated GLSL export (:mod:`clbl.testing.pipeline`)
in W worker processes; any exception there is a bug.  It prints the outcome per stage, the
first failures with their traceback, writes ``out/bench/fuzz_pipeline.json`` (every 50 cases
too, marked ``partial``) and exits 1 when any case failed.

Every outcome of the front-end fuzz is counted: accepted, :class:`ShaderError` by kind, and any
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
import signal
import sys
import time
import traceback
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from clbl.testing.fuzz import gen_mutate, gen_tokens, run_front_end, shader_corpus
from clbl.testing.programs import gen_grammar

# The table's columns, in the order the cases take turns.
GENERATORS = {"mutate": gen_mutate, "tokens": lambda rng, corpus: gen_tokens(rng),
              "grammar": lambda rng, corpus: gen_grammar(rng)}
STRATEGIES = tuple(GENERATORS)


class CaseTimeout(Exception):
    pass


def _alarm(signum, frame):
    raise CaseTimeout()


def run_case(source: str, timeout_s: float):
    """(outcome, exception or None, traceback text or location problem, number of warnings)."""
    use_alarm = timeout_s > 0 and hasattr(signal, "SIGALRM")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if use_alarm:
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
        try:
            err, problem = run_front_end(source, "fuzz.glsl")
            outcome = "accepted" if err is None else f"ShaderError: {err.kind}"
            exc, tb = err, problem or ""
        except CaseTimeout as e:
            outcome, exc, tb = "FAIL: timeout", e, ""
        except Exception as e:  # noqa: BLE001 -- the point is to catch everything else
            outcome, exc, tb = f"FAIL: {type(e).__name__}", e, traceback.format_exc()
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
    return outcome, exc, tb, len(caught)


def fuzz(cases: int, seed: int, case_timeout: float) -> dict:
    """Run the cases; the tallies that the table and the JSON report are made of."""
    if hasattr(signal, "SIGALRM"):
        signal.signal(signal.SIGALRM, _alarm)
    rng = random.Random(seed)
    corpus = shader_corpus(ROOT / "shaders")
    r = {"table": {s: collections.Counter() for s in STRATEGIES}, "failures": [], "warned": 0,
         "kinds_seen": collections.Counter(), "badly_located": [],
         "located_kinds": collections.Counter(), "slowest": (0.0, "")}
    t0 = time.perf_counter()
    for case in range(cases):
        strategy = STRATEGIES[case % len(STRATEGIES)]
        source = GENERATORS[strategy](rng, corpus)
        c0 = time.perf_counter()
        outcome, exc, tb, nwarn = run_case(source, case_timeout)
        dt = time.perf_counter() - c0
        if dt > r["slowest"][0]:
            r["slowest"] = (dt, source)
        r["table"][strategy][outcome] += 1
        r["warned"] += nwarn > 0
        if outcome.startswith("ShaderError") and tb:
            r["located_kinds"][tb] += 1
            r["badly_located"].append({"case": case, "strategy": strategy, "problem": tb,
                                       "message": str(exc)[:500], "source": source[:1000]})
        if outcome.startswith("FAIL"):
            r["failures"].append({"case": case, "strategy": strategy, "outcome": outcome,
                                  "message": str(exc)[:500], "source": source[:2000],
                                  "traceback": tb[-4000:]})
            r["kinds_seen"][outcome] += 1
    r["elapsed"] = time.perf_counter() - t0
    return r


def print_table(r: dict, cases: int, seed: int, show: int) -> collections.Counter:
    """Print the outcome table and the first failures; return the totals per outcome."""
    table, elapsed = r["table"], r["elapsed"]
    outcomes = sorted({o for c in table.values() for o in c},
                      key=lambda o: (o.startswith("FAIL"), o != "accepted", o))
    width = max([len(o) for o in outcomes] + [7])

    def row(label: str, counts, total) -> str:
        return f"{label:<{width}} " + " ".join(f"{n:>8}" for n in counts) + f" {total:>8}"

    print(f"clbl front-end fuzz: {cases} cases, seed {seed}, {elapsed:.1f} s "
          f"({1e3 * elapsed / max(cases, 1):.2f} ms/case)")
    header = row("outcome", STRATEGIES, "total")
    print(header)
    print("-" * len(header))
    totals = collections.Counter()
    for o in outcomes:
        counts = [table[s][o] for s in STRATEGIES]
        totals[o] = sum(counts)
        print(row(o, counts, totals[o]))
    print("-" * len(header))
    print(row("total", [sum(table[s].values()) for s in STRATEGIES], cases))
    print(f"cases that raised Python warnings: {r['warned']}")
    print(f"slowest case: {r['slowest'][0]:.3f} s")
    badly_located = r["badly_located"]
    print(f"ShaderErrors not properly located: {len(badly_located)}"
          + (f" ({', '.join(f'{k}: {n}' for k, n in r['located_kinds'].most_common())})"
             if badly_located else ""))
    for b in badly_located[:2]:
        print(f"  e.g. case {b['case']}: {b['problem']}: {b['source'][:80]!r}")
    print(f"non-ShaderError failures: {len(r['failures'])}")
    for f in r["failures"][:show]:
        print(f"\n--- case {f['case']} ({f['strategy']}): {f['outcome']}: {f['message'][:200]}")
        print("source:\n" + f["source"][:600])
        tb_lines = f["traceback"].rstrip().split("\n")
        if len(tb_lines) > 14:
            tb_lines = tb_lines[:3] + ["  ..."] + tb_lines[-10:]
        print("\n".join(tb_lines))
    return totals


def json_report(r: dict, totals: collections.Counter, cases: int, seed: int) -> dict:
    return {
        "cases": cases, "seed": seed, "elapsed_s": round(r["elapsed"], 3),
        "by_strategy": {s: dict(r["table"][s]) for s in STRATEGIES}, "totals": dict(totals),
        "accepted": totals["accepted"],
        "shader_errors": {o.split(": ", 1)[1]: n for o, n in totals.items()
                          if o.startswith("ShaderError")},
        "non_shader_errors": len(r["failures"]), "failure_kinds": dict(r["kinds_seen"]),
        "cases_with_warnings": r["warned"], "slowest_case_s": round(r["slowest"][0], 4),
        "slowest_case_source": r["slowest"][1][:4000],
        "badly_located_shader_errors": len(r["badly_located"]),
        "badly_located_kinds": dict(r["located_kinds"]),
        "badly_located_examples": r["badly_located"][:20],
        "failures": r["failures"][:50],
    }


WIDTHS = (("dataflow",), ("gradient",))


def _pipeline_case(args):
    """One pipeline case in a worker, under an alarm (a hang is a failure too)."""
    from clbl.testing.pipeline import Outcome, run_pipeline

    source, widths, timeout_s = args
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return run_pipeline(source, widths=widths)
    except CaseTimeout:
        return Outcome(source, failed_stage="timeout", error=f"over {timeout_s:.0f} s")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)


def fuzz_pipeline(cases: int, seed: int, workers: int, timeout_s: float,
                  save=None) -> dict:
    """Run ``cases`` valid generated shaders through the pipeline; tallies and failures.
    Replace-all alternates between the dataflow and gradient width models (each compiles its
    own variant, the slowest step; the search fits dataflow widths on every case).  ``save``
    (a callable taking the tallies so far) runs every 50 cases, so a long run that is stopped
    keeps what it found."""
    import multiprocessing

    from clbl.testing.pipeline import STAGES, valid_shaders

    gen = valid_shaders(seed)
    sources, tries = [], 0
    for tries, src in gen:
        sources.append(src)
        if len(sources) == cases:
            break
    t0 = time.perf_counter()
    r = {"cases": cases, "generated": tries, "failed": collections.Counter(), "failures": [],
         "seconds": collections.defaultdict(float), "with_piecewise": 0, "candidates": 0,
         "nonfinite_cases": 0}
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(workers, maxtasksperchild=50) as pool:
        for k, out in enumerate(pool.imap_unordered(_pipeline_case,
                                                    [(s, WIDTHS[i % 2], timeout_s)
                                                     for i, s in enumerate(sources)])):
            for stage, sec in out.seconds.items():
                r["seconds"][stage] += sec
            r["candidates"] += out.candidates
            r["with_piecewise"] += out.piecewise > 0
            r["nonfinite_cases"] += out.nonfinite_pixels > 0
            if out.failed_stage:
                r["failed"][out.failed_stage] += 1
                r["failures"].append({"stage": out.failed_stage, "error": out.error,
                                      "source": out.source[:2000],
                                      "traceback": out.traceback})
            if (k + 1) % 50 == 0:
                if save is not None:
                    save(dict(r, done=k + 1, elapsed=time.perf_counter() - t0,
                              stages=list(STAGES)))
                print(f"  {k + 1}/{cases} cases, {sum(r['failed'].values())} failed, "
                      f"{time.perf_counter() - t0:.0f} s", flush=True)
    r["elapsed"] = time.perf_counter() - t0
    r["stages"] = list(STAGES)
    return r


def print_pipeline(r: dict, show: int) -> None:
    from bench._table import table

    n = r["cases"]
    print(f"clbl pipeline fuzz: {n} valid shaders (from {r['generated']} generated), "
          f"{r['elapsed']:.0f} s; {r['with_piecewise']} with a piecewise candidate, "
          f"{r['candidates'] / max(n, 1):.1f} candidates on average, "
          f"{r['nonfinite_cases']} with NaN/Inf pixels")
    rows = [[stage, n - sum(r["failed"][s] for s in r["stages"][:i]) - r["failed"][stage],
             r["failed"][stage], f"{r['seconds'][stage] / max(n, 1):.2f}"]
            for i, stage in enumerate(r["stages"])]
    rows.append(["timeout", "", r["failed"]["timeout"], ""])
    print(table(["stage", "passed", "failed (exception)", "s/case"],
                [[str(c) for c in row] for row in rows]))
    for f in r["failures"][:show]:
        print(f"\n--- {f['stage']}: {f['error'][:300]}\nsource:\n{f['source'][:800]}")
        print("\n".join(f["traceback"].rstrip().split("\n")[-12:]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=str(ROOT / "out" / "bench" / "fuzz.json"))
    ap.add_argument("--case-timeout", type=float, default=10.0,
                    help="seconds before a case counts as a timeout failure (0: none)")
    ap.add_argument("--show", type=int, default=5, help="failures to print in full")
    ap.add_argument("--pipeline", type=int, metavar="N",
                    help="fuzz the whole pipeline on N valid generated shaders instead")
    ap.add_argument("--workers", type=int, default=2, help="processes for --pipeline")
    args = ap.parse_args(argv)

    if args.pipeline:
        path = Path(args.json).with_name("fuzz_pipeline.json")
        path.parent.mkdir(parents=True, exist_ok=True)

        def save(r, partial=True):
            tmp = path.with_suffix(".tmp")  # replaced whole: a stop never leaves half a file
            tmp.write_text(json.dumps(dict(r, partial=partial), indent=2, default=str))
            tmp.replace(path)

        try:
            r = fuzz_pipeline(args.pipeline, args.seed, args.workers, args.case_timeout * 30,
                              save=save)
        except KeyboardInterrupt:
            print(f"interrupted; {path} holds the cases done before the last save (partial)")
            return 130
        print_pipeline(r, args.show)
        save(r, partial=False)
        print(f"wrote {path}")
        return 1 if r["failures"] else 0
    r = fuzz(args.cases, args.seed, args.case_timeout)
    totals = print_table(r, args.cases, args.seed, args.show)
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(json_report(r, totals, args.cases, args.seed), indent=2))
    print(f"wrote {path}")
    return 1 if r["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
