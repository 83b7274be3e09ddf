"""The evaluation protocol (method.md section 6): render a shader at 1 spp,
n spp and the 2048-spp ground truth on a view set, measure errors and
kernel times in the same run."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from clbl.metrics import psnr, rmse, rmse_per_view
from clbl.metrics.timing import time_kernels
from clbl.render import RenderSettings, ShaderProgram
from clbl.scene import SEEDS, view_set
from clbl.shader import Shader


@dataclass(frozen=True)
class Protocol:
    """Sample counts, seeds and pixel filter; defaults are clbl's protocol."""

    spp_truth: int = 2048
    spp_baseline: int = 16
    sigma_px: float = 0.5
    footprint: str = "diagonal"
    # band-limited renders antialias the horizon by the plane's analytic coverage
    # (the point-sampled 1-spp baseline never does; n-spp renders sample it)
    coverage: bool = True
    seeds: dict = field(default_factory=lambda: dict(SEEDS))
    timing_rounds: int = 9  # interleaved rounds; each method's fastest is reported

    @property
    def settings(self) -> RenderSettings:
        return RenderSettings(self.sigma_px, self.footprint)

    @property
    def bl_settings(self) -> RenderSettings:
        """Settings of band-limited (one shading sample, footprint-aware) renders."""
        return RenderSettings(self.sigma_px, self.footprint, self.coverage)


@dataclass
class Evaluation:
    """Images (V, H, W, C) by method, errors against the ground truth, kernel times."""

    shader: str
    views: list
    images: dict[str, np.ndarray]
    rmse: dict[str, float]
    rmse_per_view: dict[str, list[float]]
    times: dict[str, float]
    device: str

    def metrics(self) -> dict:
        base = next(k for k in self.rmse if k.endswith("spp") and k != "1spp")
        ss = f"ss{base[:-3]}"
        ratios = {}
        if self.times:
            ratios[f"{ss}_over_1spp"] = self.times[base] / self.times["1spp"]
            for name in self.times:
                if name not in ("1spp", base):
                    ratios[f"{ss}_over_{name}"] = self.times[base] / self.times[name]
                    ratios[f"{name}_over_1spp"] = self.times[name] / self.times["1spp"]
        return {
            "shader": self.shader,
            "views": [v.name for v in self.views],
            "rmse": self.rmse,
            "rmse_per_view": self.rmse_per_view,
            "psnr": {k: psnr(v) for k, v in self.rmse.items()},
            "time_s": self.times,
            "time_ratio": ratios,
            "device": self.device,
        }


def evaluate(shader: Shader, views, protocol: Protocol = Protocol(), timing: bool = True,
             program: ShaderProgram | None = None,
             variants: dict[str, ShaderProgram] | None = None) -> Evaluation:
    """Render ``shader`` on ``views`` (a list of View or a view-set name) and score it.

    ``variants`` are other programs of the same shader (band-limited ones) rendered
    at one sample per pixel, scored and timed in the same run."""
    if isinstance(views, str):
        views = list(view_set(views))
    program = program or ShaderProgram(shader.root)
    s = protocol.settings
    base = f"{protocol.spp_baseline}spp"
    launches = {
        "1spp": program.launch_1spp(views, s),
        base: program.launch_ss(views, protocol.spp_baseline, protocol.seeds["baseline"], s),
        "truth": program.launch_ss(views, protocol.spp_truth, protocol.seeds["ground_truth"], s),
    }
    for name, variant in (variants or {}).items():
        launches[name] = variant.launch_1spp(views, protocol.bl_settings)
    images = {name: read(launch()) for name, (launch, read) in launches.items()}
    truth = images["truth"]
    scored = [k for k in launches if k != "truth"]
    errors = {k: rmse(images[k], truth) for k in scored}
    per_view = {k: rmse_per_view(images[k], truth) for k in scored}
    times = {}
    if timing:
        timed = time_kernels({name: launches[name][0] for name in scored}, warmup=1,
                             rounds=protocol.timing_rounds)
        times = {name: t.min_s for name, t in timed.items()}
    return Evaluation(shader.name, views, images, errors, per_view, times,
                      program.device.description)
