"""``clbl run`` and ``clbl search``: one experiment end to end — search, fit, evaluate
on training and held-out views with kernel times from the same run, and write images,
metrics, the exported GLSL and a report; interrupted, whatever it has, marked."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from clbl.bandlimit.widths import DEFAULT_MODEL_CHOICE, DEFAULT_SEARCH
from clbl.codegen.opencl import program_source
from clbl.codegen.pretty import pretty
from clbl.experiments.config import experiment_from_dict
from clbl.experiments.results import record_source
from clbl.experiments.schema import source_options
from clbl.export.forms import export_all
from clbl.export.gl import GLRenderer
from clbl.export.validate import check_all
from clbl.export.viewer import viewer_html
from clbl.ga.presets import preset
from clbl.ga.search import SearchResult, run_search
from clbl.interrupt import PHASES, checkpoint, sigint_ignored
from clbl.io import write_image
from clbl.ir import nodes as N
from clbl.lang.conventions import SourceOptions
from clbl.metrics import rmse
from clbl.protocol import (Protocol, check_memory, evaluate_motion, evaluation_methods,
                           image_channels)
from clbl.render import ShaderProgram
from clbl.report.experiment import write_experiment_report
from clbl.report.outputs import write_images, write_json, write_motion_preview, write_text
from clbl.scene import view_set
from clbl.scene.paths import path_views
from clbl.scene.views import with_scene
from clbl.shader import load


def _views(name: str, scene) -> list:
    return with_scene(view_set(name, scene.size, scene.size), scene.geometry, scene.texture_scale)


def summary(config, result: SearchResult) -> dict:
    """The JSON-able metrics of one experiment (what a sweep collects); after Ctrl-C,
    what was known (no ``rmse`` without the final evaluation)."""
    data: dict[str, Any] = {}
    if result.training is not None:
        data |= result.training.metrics()
    data |= {
        "name": config.name or Path(config.shader).stem, "shader": str(config.shader),
        "entry": config.entry, "kernel": config.search.kernel, "preset": config.search.preset,
        "seed": config.search.seed, "search_widths": list(config.search.widths),
        "search_width_choice": config.search.width_choice,
        "geometry": config.scene.geometry, "texture_scale": config.scene.texture_scale,
        "chosen": result.chosen,
        "genome": None if result.genome is None else "".join("1" if b else "0"
                                                            for b in result.genome),
        "coefficients": {str(k): v for k, v in result.coefficients.items()},
        # the whole shader by the local sampling rule at this many points (the search's
        # fallback from a result worse than one sample; search.fallback says why), or null
        "local_samples": result.local_samples,
        # the fallback's rule: "local" or "faded" (at local_samples points), "split" (the
        # chosen nodes' result at local_samples points, clbl.bandlimit.local.split), "cells"
        # (the cell rule, clbl.bandlimit.lattice), or null
        "fallback_rule": result.fallback_rule,
        # the faded rule's scale of the footprint its far field is taken under, or null
        "fade_scale": result.fade_scale,
        # chosen nodes under the local sampling rule instead of a closed form: site -> points
        "sampled": {str(k): v for k, v in result.sampled.items()},
        "fit": result.train_error, "search": result.stats, "pareto": result.pareto,
        "interrupted": result.interrupted, "interrupted_in": result.interrupted_in,
    }
    if result.heldout is not None:
        held = result.heldout.metrics()
        data |= {"rmse_heldout": result.heldout.rmse,
                 "rmse_heldout_per_view": result.heldout.rmse_per_view,
                 "flip_heldout": held["flip"], "ssim_heldout": held["ssim"],
                 "nonfinite_heldout": result.heldout.nonfinite,
                 "contrast_loss_heldout": held["contrast_loss"],
                 "equal_cost_heldout": held["equal_cost"],
                 "supersampling_heldout": held["supersampling"]}
    return data


def source_dict(source: SourceOptions) -> dict:
    """``source`` as an experiment config's ``entry`` and ``source`` keys."""
    fields = {"convention": source.convention, "output": source.output,
              "defines": dict(source.defines), "include": [str(d) for d in source.include_dirs],
              "uniforms": {k: list(v) for k, v in source.uniforms.items()},
              "canvas": list(source.canvas), "canvas_span": float(source.span)}
    return {"entry": source.entry, "source": {k: v for k, v in fields.items() if v is not None}}


def search_config(shader, source: SourceOptions, preset_name: str, seed: int, kernel: str,
                  objectives, size: int, widths=DEFAULT_SEARCH, geometry: str = "plane",
                  width_choice: str = DEFAULT_MODEL_CHOICE):
    """The experiment ``clbl search`` runs: its options on clbl's protocol, with the images
    but without the GLSL export and the report."""
    return experiment_from_dict({
        "shader": str(shader), **source_dict(source),
        "scene": {"size": size, "geometry": geometry},
        "search": {"preset": preset_name, "seed": seed, "kernel": kernel,
                   "objectives": list(objectives), "widths": list(widths),
                   "width_choice": width_choice},
        "output": {"images": True, "export_glsl": False, "report": False}})


def run_experiment(config, out: Path, show_progress: bool = True) -> dict:
    """Run ``config`` (an ExperimentConfig) into ``out``; returns its summary, also written
    as metrics.json.  The shader is copied into ``out`` (see :mod:`.results`).

    Ctrl-C at any moment still writes metrics.json, marked ``"interrupted": true`` with
    the phases it stopped (``interrupted_in``) and whatever was known by then; after an
    incomplete final evaluation, the GLSL export and the report are left out."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    data: dict[str, Any] = {"name": config.name or Path(config.shader).stem,
                            "shader": str(config.shader), "interrupted": True,
                            "interrupted_in": []}
    phase = "start"
    try:
        shader = load(config.shader, source_options(config))
        train = _views(config.scene.train_views, config.scene)
        heldout = _views(config.scene.heldout_views, config.scene)
        for views in (train, heldout):  # the final evaluation's images, before any work
            check_memory(views, image_channels(shader),
                         evaluation_methods(3 + bool(shader.hand_antialiased)))
        source = record_source(out, config.shader, shader)
        data |= source
        compared = {}
        if shader.hand_antialiased:  # scored as written ("hand") beside clbl's of its pattern
            compared["hand"] = ShaderProgram(shader.root)
            shader = shader.hand_removed()
        protocol = Protocol(spp_truth=config.protocol.spp_truth,
                            spp_baseline=config.protocol.spp_baseline,
                            baseline_kind=config.protocol.baseline,
                            sigma_px=config.scene.sigma_px, footprint=config.scene.footprint,
                            coverage=config.scene.horizon_coverage)
        phase = "search"  # run_search handles Ctrl-C in its own phases
        result = run_search(shader, preset(config.search.preset), config.search.seed,
                            config.search.kernel, tuple(config.search.objectives),
                            log_path=out / "log.jsonl", show_progress=show_progress,
                            protocol=protocol, size=config.scene.size,
                            train_views=train, heldout_views=heldout,
                            widths=tuple(config.search.widths), compared=compared,
                            width_choice=config.search.width_choice)
        data = summary(config, result) | source | (
            {"hand_antialiased": True} if compared else {})
        phase = "export"
        complete = _write_outputs(config, result, out, data, protocol, shader)
        motion = None
        if config.scene.motion is not None and complete:
            phase = "motion"
            motion = _motion(config, result, protocol, out, data)
        if config.output.report and complete:
            phase = "report"
            checkpoint("report")
            write_experiment_report(data, result, out, motion)
    except KeyboardInterrupt:  # (run_search returns on Ctrl-C: "search" is the glue around it)
        data["interrupted"] = True
        data["interrupted_in"] = [*data.get("interrupted_in", []), phase]
    with sigint_ignored():
        write_json(out / "metrics.json", data)
    return data


def _write_outputs(config, result: SearchResult, out: Path, data: dict,
                   protocol: Protocol, shader) -> bool:
    """The shader sources, images and GLSL export of what ``result`` holds; whether its
    evaluation was complete."""
    if result.final_root is None:
        return False
    root = result.final_root
    assert isinstance(root, N.Expr)  # (the searched shader's IR)
    header = (f"{config.shader} searched by clbl: preset={config.search.preset} "
              f"seed={config.search.seed} kernel={config.search.kernel} replaced={result.chosen}")
    write_text(out / "bandlimited.glsl", pretty(root, header=header))
    write_text(out / "bandlimited.cl", program_source(root))
    checkpoint("export")
    for ev, folder in ((result.training, "training"), (result.heldout, "heldout")):
        if config.output.images and ev is not None:
            write_images(ev, out / folder)
    complete = result.training is not None and result.heldout is not None
    if config.output.export_glsl and complete:
        files = export_all(root, header, ("source", "glsl"), shader.source)
        check_all(files, shader.source)  # never write GLSL that fails validation
        for name, text in files.items():
            write_text(out / "glsl" / name, text)
        _render_gl(result, out, data, config.output.images, protocol)

        # the original and the band-limited shader side by side in WebGL2, camera under the mouse
        original = shader.root
        assert result.training is not None  # (complete)
        # opening on the experiment's first training view: its surface and texture scale
        write_text(out / "viewer.html", viewer_html(original, root,
                                                     f"{data['name']}: clbl",
                                                     result.training.views[0].camera))
    return complete


def _motion(config, result: SearchResult, protocol: Protocol, out: Path, data: dict) -> dict:
    """The final shader along the configured camera paths: flicker and RMSE per method in
    ``data["motion"]`` (and their mean over paths in ``data["flicker"]``), an animated preview
    per path under ``out/motion/``."""
    motion = config.scene.motion
    shader = load(config.shader, source_options(config))
    root = result.final_root
    assert isinstance(root, N.Expr)  # (after a complete evaluation)
    bl = {"bl": ShaderProgram(root)}
    frames_protocol = dataclasses.replace(protocol, spp_truth=motion.spp_truth)
    found = {}
    for name in motion.paths:
        checkpoint("motion")
        views = with_scene(path_views(name, motion.frames, motion.size, motion.size),
                           config.scene.geometry, config.scene.texture_scale)
        found[name] = evaluate_motion(shader, views, frames_protocol, bl, name)
        if config.output.images:
            write_motion_preview(found[name], out / "motion" / f"{name}.png",
                                 ("1spp", found[name].evaluation.baseline, "bl", "truth"))
    data["motion"] = {name: m.metrics() for name, m in found.items()}
    methods = next(iter(found.values())).flicker
    data["flicker"] = {k: float(np.mean([m.flicker[k] for m in found.values()]))
                       for k in methods}
    return found


def describe_interrupted(data: dict) -> str:
    """What an interrupted run's metrics.json holds, in a line."""
    where = " then ".join(PHASES.get(p, p) for p in data.get("interrupted_in", [])) or "starting"
    if data.get("genome") is None:
        kept = "nothing found yet"
    elif "rmse_heldout" in data:
        kept = "the best found so far, evaluated"
    elif "rmse" in data:
        kept = "the best found so far, evaluated on the training views only"
    else:
        kept = "the best genome and widths found so far, not evaluated"
    return f"interrupted during {where}: kept {kept}"


def _render_gl(result: SearchResult, out: Path, data: dict, images: bool,
               protocol: Protocol) -> None:
    """The exported GLSL rendered by OpenGL (Mesa, EGL) on the training views, scored
    like the OpenCL render it should reproduce."""
    ev, root = result.training, result.final_root
    assert ev is not None and isinstance(root, N.Expr)  # (after a complete evaluation)
    gl = GLRenderer().render(root, ev.views, "analytic", protocol.sigma_px,
                             coverage=protocol.coverage)
    data["rmse"]["bl_gl"] = rmse(gl, ev.images["truth"])
    data["gl_vs_opencl_rmse"] = rmse(gl, ev.images["bl"])
    if images:
        for i, view in enumerate(ev.views):
            write_image(out / "training" / view.name.replace("/", "_") / "bl_gl.png", gl[i])


def run_job(config: dict, workdir: Path) -> dict:
    """Sweep job entry point: a plain-dict experiment config, run in ``workdir``."""
    data = run_experiment(experiment_from_dict(config), Path(workdir), show_progress=False)
    if data["interrupted"]:  # (local workers ignore Ctrl-C; a Dask worker may not)
        # never committed as done: the job fails, keeps its partial outputs, and reruns
        raise RuntimeError(f"job interrupted: {describe_interrupted(data)}")
    return data
