"""``clbl run``: one experiment end to end — search, fit, evaluate on training
and held-out views with kernel times from the same run, and write images,
metrics, the exported GLSL and a report."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from clbl.codegen.opencl import program_source
from clbl.ga.presets import preset
from clbl.ga.search import SearchResult, run_search
from clbl.ir.pretty import pretty
from clbl.protocol import Protocol
from clbl.report.outputs import write_images, write_json, write_text
from clbl.scene import view_set
from clbl.shader import load


def _views(name: str, scene) -> list:
    views = list(view_set(name, scene.size, scene.size))
    if scene.texture_scale is not None:
        views = [dataclasses.replace(v, camera=dataclasses.replace(
            v.camera, texture_scale=scene.texture_scale)) for v in views]
    return views


def summary(config, result: SearchResult) -> dict:
    """The JSON-able metrics of one experiment (what a sweep collects)."""
    m = result.training.metrics()
    return {
        "name": config.name or Path(config.shader).stem, "shader": str(config.shader),
        "kernel": config.search.kernel, "preset": config.search.preset,
        "seed": config.search.seed, "rmse": result.training.rmse,
        "rmse_per_view": result.training.rmse_per_view, "rmse_heldout": result.heldout.rmse,
        "time_ratio": m["time_ratio"], "time_s": m["time_s"], "chosen": result.chosen,
        "genome": "".join("1" if b else "0" for b in result.genome),
        "coefficients": {str(k): v for k, v in result.coefficients.items()},
        "fit": result.train_error, "search": result.stats, "pareto": result.pareto,
        "interrupted": result.interrupted, "device": result.training.device,
    }


def run_experiment(config, out: Path, show_progress: bool = True) -> dict:
    """Run ``config`` (an ExperimentConfig) into ``out``; returns its summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    shader = load(config.shader, config.entry)
    protocol = Protocol(spp_truth=config.protocol.spp_truth,
                        spp_baseline=config.protocol.spp_baseline,
                        sigma_px=config.scene.sigma_px, footprint=config.scene.footprint,
                        coverage=config.scene.horizon_coverage)
    result = run_search(shader, preset(config.search.preset), config.search.seed,
                        config.search.kernel, tuple(config.search.objectives),
                        log_path=out / "log.jsonl", show_progress=show_progress,
                        protocol=protocol, size=config.scene.size,
                        train_views=_views(config.scene.train_views, config.scene),
                        heldout_views=_views(config.scene.heldout_views, config.scene))
    header = (f"{config.shader} searched by clbl: preset={config.search.preset} "
              f"seed={config.search.seed} kernel={config.search.kernel} replaced={result.chosen}")
    write_text(out / "bandlimited.glsl", pretty(result.final_root, header=header))
    write_text(out / "bandlimited.cl", program_source(result.final_root))
    data = summary(config, result)
    if config.output.images:
        write_images(result.training, out / "training")
        write_images(result.heldout, out / "heldout")
    if config.output.export_glsl:
        from clbl.export.forms import export_all
        from clbl.export.validate import check_all

        files = export_all(result.final_root, header=header)
        check_all(files)  # never write GLSL that fails validation
        for name, text in files.items():
            write_text(out / "glsl" / name, text)
        _render_gl(result, out, data, config.output.images, protocol)
    if config.output.report:
        from clbl.report.experiment import write_experiment_report

        write_experiment_report(data, result, out)
    write_json(out / "metrics.json", data)
    return data


def _render_gl(result: SearchResult, out: Path, data: dict, images: bool,
               protocol: Protocol) -> None:
    """The exported GLSL rendered by OpenGL (Mesa, EGL) on the training views, scored
    like the OpenCL render it should reproduce."""
    from clbl.export.gl import GLRenderer
    from clbl.io import write_image
    from clbl.metrics import rmse

    ev = result.training
    gl = GLRenderer().render(result.final_root, ev.views, "analytic", protocol.sigma_px,
                             coverage=protocol.coverage)
    data["rmse"]["bl_gl"] = rmse(gl, ev.images["truth"])
    data["gl_vs_opencl_rmse"] = rmse(gl, ev.images["bl"])
    if images:
        for i, view in enumerate(ev.views):
            write_image(out / "training" / view.name.replace("/", "_") / "bl_gl.png", gl[i])


def run_job(config: dict, workdir: Path) -> dict:
    """Sweep job entry point: a plain-dict experiment config, run in ``workdir``."""
    from clbl.experiments.config import experiment_from_dict

    return run_experiment(experiment_from_dict(config), Path(workdir), show_progress=False)
