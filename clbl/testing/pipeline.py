"""The whole pipeline on generated valid shaders: band-limit, search, export.

A shader that passes the front end must go through every later stage without an exception:
any exception there is a bug (the front end alone is fuzzed by :mod:`clbl.testing.fuzz`).
NaN and infinite pixels are allowed (a generated shader may divide by zero); they are counted.

Stages, each on the shader as loaded:

- ``bandlimit``: every candidate replaced, each width model, the protocol's renders (ground
  truth, 1 spp, the supersampled baseline, band-limited) at a small size;
- ``search``: ``clbl search --preset quick`` at a small size, to the final evaluation;
- ``export``: the searched shader's GLSL forms, validated by glslangValidator.
"""

from __future__ import annotations

import random
import time
import traceback
from dataclasses import dataclass, field
from typing import Any

from clbl.bandlimit.widths import Width
from clbl.source.errors import ShaderError
from clbl.testing.programs import TypedProgram

STAGES = ("load", "bandlimit", "search", "export")


@dataclass
class Outcome:
    source: str
    seconds: dict[str, float] = field(default_factory=dict)
    failed_stage: str | None = None
    error: str = ""
    traceback: str = ""
    candidates: int = 0
    piecewise: int = 0
    nonfinite_pixels: int = 0


def valid_shaders(seed: int):
    """Generated programs that pass the front end (each is ``(tries, source)``)."""
    from clbl.shader import from_source

    rng = random.Random(seed)
    tries = 0
    while True:
        tries += 1
        source = TypedProgram(rng, wrong=0).program()
        try:
            from_source(source, "fuzz.glsl")
        except ShaderError:
            continue
        except Exception:  # noqa: BLE001 -- a front-end bug: the load stage records it
            pass
        yield tries, source


def _nonfinite(evaluation) -> int:
    import numpy as np

    return int(sum(np.size(img) - np.isfinite(img).sum() for img in evaluation.images.values()))


def run_pipeline(source: str, size: int = 32, spp_truth: int = 256,
                 widths: tuple[str, ...] = (Width.DATAFLOW, Width.GRADIENT)) -> Outcome:
    """Every stage on one valid shader; the first exception is recorded as the failure.
    ``widths``: the width models of the replace-all stage (the search fits dataflow widths)."""
    from clbl.bandlimit.transform import bandlimit, candidates
    from clbl.export.forms import export_all
    from clbl.export.validate import check_all
    from clbl.ga.presets import preset
    from clbl.ga.search import run_search
    from clbl.protocol import Protocol, evaluate
    from clbl.render import ShaderProgram
    from clbl.scene import view_set
    from clbl.shader import from_source

    out = Outcome(source)
    protocol = Protocol(spp_truth=spp_truth)
    state: dict[str, Any] = {}  # "shader": the Shader, "search": its SearchResult

    def load():
        state["shader"] = shader = from_source(source, "fuzz.glsl")
        kinds = candidates(shader.root)
        out.candidates, out.piecewise = len(kinds), sum(k == "piecewise" for k in kinds.values())

    def band():
        shader = state["shader"]
        views = list(view_set("paper", size, size))[:2]
        variants = {f"bl_{w}": ShaderProgram(bandlimit(shader.root, "all", "tent", w).root)
                    for w in widths}
        out.nonfinite_pixels += _nonfinite(evaluate(shader, views, protocol, variants=variants))

    def search():
        state["search"] = run_search(state["shader"], preset("quick"), size=size,
                                     show_progress=False, protocol=protocol)

    def export():
        result = state["search"]
        check_all(export_all(result.final_root, header="fuzz"))

    for stage, fn in zip(STAGES, (load, band, search, export)):
        start = time.perf_counter()
        try:
            fn()
        except Exception as exc:  # noqa: BLE001 -- every exception past the front end is a bug
            out.failed_stage, out.error = stage, f"{type(exc).__name__}: {exc}"[:500]
            out.traceback = traceback.format_exc()[-4000:]
            return out
        finally:
            out.seconds[stage] = time.perf_counter() - start
    return out
