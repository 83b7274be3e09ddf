"""The evaluation protocol (docs/method.md section 6): render a shader at 1 spp,
n spp and the 2048-spp ground truth on a view set, measure errors and
kernel times in the same run.

The baseline's sample count n is a setting (16 by default): its method is named
``f"{n}spp"`` and its time ratios ``f"ss{n}_over_..."``, through :func:`baseline_name`
and :func:`speedup_name`, so results of any baseline read the same way and those of
the default keep their ``16spp`` / ``ss16_over_bl`` keys.

The baseline is a supersampler as a user would write it (docs/sampling.md): ``stratified``
(the default) is a fixed stratified set of Gaussian offsets computed once, rotated per pixel,
so a sample costs about one one-sample shade; ``random`` is the paper's kind, independent
Gaussian samples per pixel.  The other kind is rendered in the same run as ``16spp_random``
(or ``16spp_stratified``), so a result carries the ratio against both; every time ratio over
the baseline is cross-checked by ``16x1spp_over_...``, n times the 1-spp time over the
method's."""

from __future__ import annotations

import functools
import math
import numbers
import os
import re
import dataclasses
from dataclasses import dataclass, field

import numpy as np

from clbl.lang import types as T
from clbl.metrics import count_nonfinite, perceptual, psnr, rmse, rmse_per_view
from clbl.metrics.bands import contrast_losses, octaves
from clbl.metrics.timing import time_kernels
from clbl.render import RenderSettings, ShaderProgram
from clbl.scene import SEEDS, view_set
from clbl.scene.sampling import BASELINES
from clbl.shader import Shader


MIN_SPP_BASELINE = 2  # one sample is the 1spp method itself
GIB = 1 << 30
#: sample counts of the supersampler's cost curve, beside 1 spp and the baseline's n: what
#: supersampling buys per sample, against which a band-limited shader's cost is read
CURVE_SPP = (2, 4, 8)
#: the most samples the equal-cost supersampler takes; a band-limited shader that costs more
#: is compared with this many, and its equal-cost entry says ``capped``
EQUAL_COST_MAX_SPP = 256


def equal_cost_spp(cost: float) -> int:
    """The samples a supersampler takes for the time of a shader costing ``cost`` one-sample
    shades: ``cost`` rounded up (a stratified sample costs about one shade, docs/sampling.md),
    at least 1 and at most EQUAL_COST_MAX_SPP."""
    if not math.isfinite(cost):
        return EQUAL_COST_MAX_SPP
    return max(1, min(EQUAL_COST_MAX_SPP, math.ceil(cost - 1e-9)))


def baseline_name(spp: int) -> str:
    """The method name of the ``spp``-sample supersampled baseline: ``16spp``."""
    return f"{spp}spp"


def speedup_name(spp: int, method: str) -> str:
    """The time-ratio key of the ``spp``-sample baseline over ``method``: ``ss16_over_bl``."""
    return f"ss{spp}_over_{method}"


def shades_name(spp: int, method: str) -> str:
    """The key of n one-sample shades' time over ``method``'s: ``16x1spp_over_bl``."""
    return f"{spp}x1spp_over_{method}"


def other_kind(kind: str) -> str:
    """The kind of baseline not chosen (``random`` when it is ``stratified``)."""
    (other,) = set(BASELINES) - {kind}
    return other


def other_baseline(spp: int, kind: str) -> str:
    """The method name of the kind of baseline not chosen, rendered beside it:
    ``16spp_random`` when the baseline is stratified."""
    return f"{baseline_name(spp)}_{other_kind(kind)}"


def baseline_spp(methods) -> int:
    """The baseline's sample count among method names (``rmse`` keys of a result)."""
    counts = [int(m.group(1)) for m in map(re.compile(r"(\d+)spp").fullmatch, methods)
              if m and m.group(1) != "1"]
    if len(counts) != 1:
        raise ValueError(f"expected one n-spp baseline among {sorted(methods)}")
    return counts[0]


class ProtocolError(ValueError):
    """Settings an evaluation cannot run with; the message names the setting."""


def memory_limit() -> int:
    """Bytes an evaluation may plan to hold: half this machine's memory, at most 8 GiB
    (beyond that the OOM killer, not an error message, would end the run)."""
    try:
        physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError):
        physical = 16 * GIB
    return min(8 * GIB, physical // 2)


def evaluation_bytes(views, channels: int, methods: int) -> int:
    """About the memory an evaluation of ``methods`` renders of ``views`` holds at its peak:
    each method's float32 image on the device, on the host and once more while it is read,
    plus the metric's float64 temporaries of one view."""
    values = len(views) * views[0].width * views[0].height * channels
    return 12 * values * methods + 32 * values // max(len(views), 1)


def image_channels(shader: Shader) -> int:
    """Channels of the shader's images: 1 (grey) or 3 (RGB)."""
    return T.size(shader.root.ty)


def evaluation_methods(compared: int, timing: bool = True, compare_baselines: bool = True) -> int:
    """The images an evaluation of ``compared`` band-limited programs holds at once: 1 spp,
    the baseline (and the other kind), the ground truth and each program; timed, each one's
    equal-cost supersampler too, and the cost curve's supersamplers (their device buffers)."""
    return 3 + compare_baselines + compared + (compared + len(CURVE_SPP) if timing else 0)


def check_memory(views, channels: int, methods: int) -> None:
    """Refuse an evaluation whose images would not fit :func:`memory_limit`."""
    need, limit = evaluation_bytes(views, channels, methods), memory_limit()
    if need > limit:
        v = views[0]
        raise ProtocolError(
            f"{len(views)} view(s) of {v.width}x{v.height} px, {channels} channel(s) "
            f"and {methods} methods would need about {_gib(need)} for the images; "
            f"the limit is {_gib(limit)} (half this machine's memory, at most 8 GiB)")


def _gib(n: int) -> str:
    return f"{n / GIB:.1f} GiB" if n < 1024 * GIB else f"{n / (1024 * GIB):.1f} TiB"


def _integer(x) -> bool:
    return isinstance(x, numbers.Integral) and not isinstance(x, bool)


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
    baseline_kind: str = "stratified"  # BASELINES; the other kind is rendered beside it
    compare_baselines: bool = True

    def __post_init__(self):
        if self.baseline_kind not in BASELINES:
            raise ProtocolError(f"baseline must be one of {', '.join(BASELINES)}, "
                                f"got {self.baseline_kind!r}")
        # numbers.*: numpy scalars are fine, bools and strings are slips
        if not _integer(self.spp_baseline) or self.spp_baseline < MIN_SPP_BASELINE:
            raise ProtocolError(f"spp_baseline must be an integer >= {MIN_SPP_BASELINE} "
                                f"(1 sample is the 1spp method), got {self.spp_baseline!r}")
        if not _integer(self.spp_truth) or self.spp_truth < 1:
            raise ProtocolError(f"spp_truth must be a positive integer, got {self.spp_truth!r}")
        if not (isinstance(self.sigma_px, numbers.Real) and not isinstance(self.sigma_px, bool)
                and 0 < self.sigma_px < math.inf):
            raise ProtocolError(f"sigma_px must be a finite number > 0, got {self.sigma_px!r}")

    @property
    def baseline(self) -> str:
        return baseline_name(self.spp_baseline)

    @property
    def settings(self) -> RenderSettings:
        return RenderSettings(self.sigma_px, self.footprint)

    @property
    def bl_settings(self) -> RenderSettings:
        """Settings of band-limited (one shading sample, footprint-aware) renders."""
        return RenderSettings(self.sigma_px, self.footprint, self.coverage)


@dataclass
class Supersampled:
    """The baseline's kind of supersampler at ``spp`` samples: its cost in one-sample shades
    (its kernel time over the 1-spp one's, in the same timing rounds), its error against the
    ground truth, and its image where an equal-cost comparison shows it."""

    spp: int
    cost: float
    rmse: float
    rmse_per_view: list[float]
    flip: float | None = None
    flip_per_view: list[float] | None = None
    image: np.ndarray | None = None

    def curve_point(self) -> dict:
        return {"spp": self.spp, "cost": self.cost, "rmse": self.rmse, "flip": self.flip}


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
    spp_baseline: int = 16
    # method -> non-finite pixel counts (NonFinite.as_dict), for methods that have any
    nonfinite: dict[str, dict] = field(default_factory=dict)
    baseline_kind: str = "stratified"
    # the baseline's kind of supersampler at other sample counts, rendered and timed in the
    # same run (timed evaluations only): spp -> Supersampled; 1 and the baseline's n included
    supersampled: dict[int, Supersampled] = field(default_factory=dict)

    @property
    def baseline(self) -> str:
        """The supersampled baseline's method name (``16spp``)."""
        return baseline_name(self.spp_baseline)

    @functools.cached_property
    def perceptual(self) -> dict[str, dict[str, list]]:
        """Per scored method: FLIP maps, mean FLIP and SSIM of each view against the ground
        truth (clbl.metrics.perceptual), computed once, when first asked for."""
        truth = self.images["truth"]
        return {m: perceptual.per_view(self.images[m], truth) for m in self.rmse}

    @functools.cached_property
    def contrast_loss(self) -> dict[str, list[dict]]:
        """Per scored method, the footprint octaves where it has lost the contrast the ground
        truth keeps (clbl.metrics.bands): empty lists for a faithful image."""
        v, h, w, c = self.images["truth"].shape
        bands = octaves(self.views, np.arange(h * w))
        truth = self.images["truth"].reshape(v, h * w, c)
        return {m: contrast_losses(self.images[m].reshape(v, h * w, -1), truth, bands)
                for m in self.rmse}

    def metrics(self) -> dict:
        base, n = self.baseline, self.spp_baseline
        ratios = {}
        if self.times:
            one = self.times["1spp"]
            ratios[speedup_name(n, "1spp")] = self.times[base] / one
            for name in self.times:
                if name not in ("1spp", base):
                    ratios[speedup_name(n, name)] = self.times[base] / self.times[name]
                    ratios[shades_name(n, name)] = n * one / self.times[name]
                    ratios[f"{name}_over_1spp"] = self.times[name] / one
        equal_cost = self.equal_cost()
        return {
            "shader": self.shader,
            "views": [v.name for v in self.views],
            "rmse": self.rmse,
            "rmse_per_view": self.rmse_per_view,
            "psnr": {k: psnr(v) for k, v in self.rmse.items()},
            # perceptual error beside RMSE: mean FLIP (lower is better) and SSIM (1 is a
            # perfect match), each the mean over views of the per-view figure
            "flip": {k: float(np.mean(p["flip"])) for k, p in self.perceptual.items()},
            "flip_per_view": {k: p["flip"] for k, p in self.perceptual.items()},
            "ssim": {k: float(np.mean(p["ssim"])) for k, p in self.perceptual.items()},
            "ssim_per_view": {k: p["ssim"] for k, p in self.perceptual.items()},
            "perceptual_settings": perceptual.SETTINGS,
            "time_s": self.times,
            "time_ratio": ratios,
            "device": self.device,
            "spp_baseline": n,
            "baseline": self.baseline_kind,
            # pixels with a NaN or infinite channel, per method (the metrics count each such
            # value as an error of 1); empty when every pixel is finite
            "nonfinite": self.nonfinite,
            # the footprint octaves where a method lost the contrast the truth keeps (a flat
            # or black image where the pattern shows), per method that did
            "contrast_loss": {k: v for k, v in self.contrast_loss.items() if v},
            # each band-limited method against the supersampler that costs what it costs
            # (equal_cost), and the supersampler's error against its cost (1, 2, 4, 8, n spp)
            "equal_cost": equal_cost,
            "supersampling": {"kind": self.baseline_kind, "points": [
                self.supersampled[m].curve_point() for m in sorted(self.supersampled)]},
        }

    def shown_images(self) -> dict[str, np.ndarray]:
        """The images a person looks at: every method's, then each equal-cost supersampler
        (named as the baseline is: ``4spp``) that is not one of them."""
        shown = dict(self.images)
        for spp, ss in sorted(self.supersampled.items()):
            if ss.image is not None:
                shown.setdefault(baseline_name(spp), ss.image)
        return shown

    def view_errors(self, method: str) -> list[float] | None:
        """RMSE per view of a method or of a supersampler among shown_images (None: truth)."""
        if method in self.rmse_per_view:
            return self.rmse_per_view[method]
        ss = next((s for n, s in self.supersampled.items() if baseline_name(n) == method), None)
        return None if ss is None else ss.rmse_per_view

    def compared_methods(self) -> list[str]:
        """The methods beside the point-sampled and supersampled baselines: the band-limited
        shaders (and a hand-antialiased shader as written)."""
        baselines = {"1spp", self.baseline, other_baseline(self.spp_baseline, self.baseline_kind)}
        return [m for m in self.rmse if m not in baselines]

    def equal_cost(self) -> dict[str, dict]:
        """Per compared method, with kernel times: its cost in one-sample shades, the samples
        a supersampler takes in that time (equal_cost_spp) and both errors, RMSE and FLIP, with
        the method's over the supersampler's (below 1: the method is the better use of the
        time)."""
        out = {}
        for m in self.compared_methods():
            if m not in self.times or not self.supersampled:
                continue
            cost = self.times[m] / self.times["1spp"]
            spp = equal_cost_spp(cost)
            ss = self.supersampled.get(spp)
            if ss is None:
                continue
            flip = float(np.mean(self.perceptual[m]["flip"]))
            out[m] = {"cost": cost, "spp": spp, "capped": cost > EQUAL_COST_MAX_SPP,
                      "rmse": self.rmse[m], "rmse_supersampled": ss.rmse,
                      "rmse_ratio": _over(self.rmse[m], ss.rmse),
                      "flip": flip, "flip_supersampled": ss.flip,
                      "flip_ratio": None if ss.flip is None else _over(flip, ss.flip)}
        return out


def _over(a: float, b: float) -> float:
    return a / b if b > 0 else (1.0 if a == b else math.inf)


def evaluate(shader: Shader, views, protocol: Protocol = Protocol(), timing: bool = True,
             program: ShaderProgram | None = None,
             variants: dict[str, ShaderProgram] | None = None,
             reuse: Evaluation | None = None, changed: frozenset[str] = frozenset()
             ) -> Evaluation:
    """Render ``shader`` on ``views`` (a list of View or a view-set name) and score it.

    ``variants`` are other programs of the same shader (band-limited ones) rendered
    at one sample per pixel, scored and timed in the same run.  ``reuse``: an evaluation of
    the same shader, views and protocol whose images are taken for every method but those
    in ``changed`` instead of rendered again (the ground truth above all: a search that
    replaces its result after evaluating it renders the replacement alone); every method is
    still timed, in this run's rounds."""
    if isinstance(views, str):
        views = list(view_set(views))
    if reuse is not None and (list(reuse.views) != list(views) or reuse.shader != shader.name
                              or reuse.spp_baseline != protocol.spp_baseline):
        raise ValueError("an evaluation is reused on the shader, views and protocol it was "
                         "made on")
    check_memory(views, image_channels(shader),
                 evaluation_methods(len(variants or {}), timing, protocol.compare_baselines))
    program = program or ShaderProgram(shader.root)
    s = protocol.settings
    base = protocol.baseline
    n, kind = protocol.spp_baseline, protocol.baseline_kind
    launches = {
        "1spp": program.launch_1spp(views, s),
        base: program.launch_ss(views, n, protocol.seeds["baseline"], s, BASELINES[kind]),
        "truth": program.launch_ss(views, protocol.spp_truth, protocol.seeds["ground_truth"], s),
    }
    if protocol.compare_baselines:
        other = other_baseline(n, kind)
        launches[other] = program.launch_ss(views, n, protocol.seeds["baseline"], s,
                                            BASELINES[other_kind(kind)])
    for name, variant in (variants or {}).items():
        launches[name] = variant.launch_1spp(views, protocol.bl_settings)
    kept = {} if reuse is None else {name: image for name, image in reuse.images.items()
                                     if name in launches and name not in changed}
    images = {name: kept[name] if name in kept else read(launch())
              for name, (launch, read) in launches.items()}
    names = [v.name for v in views]
    nonfinite = {name: count.as_dict(names) for name, count in
                 ((name, count_nonfinite(image)) for name, image in images.items())
                 if count.pixels}
    truth = images["truth"]
    scored = [k for k in launches if k != "truth"]
    errors = {k: rmse(images[k], truth) for k in scored}
    per_view = {k: rmse_per_view(images[k], truth) for k in scored}
    times = {}
    curve = {}
    if timing:
        # the cost curve's counts are timed in the same rounds as the baseline they lead up to
        curve = {m: program.launch_ss(views, m, protocol.seeds["baseline"], s, BASELINES[kind])
                 for m in CURVE_SPP if m != n}
        timed = time_kernels({name: launches[name][0] for name in scored}
                             | {("curve", m): launch for m, (launch, _) in curve.items()},
                             warmup=1, rounds=protocol.timing_rounds)
        times = {name: t.min_s for name, t in timed.items() if name in launches}
        curve_times = {m: timed[("curve", m)].min_s for m in curve}
    ev = Evaluation(shader.name, views, images, errors, per_view, times,
                    program.device.description, protocol.spp_baseline, nonfinite, kind)
    if timing:
        ev.supersampled = supersampled(ev, program, protocol, launches["1spp"][0], curve,
                                       curve_times)
    return ev


def supersampled(ev: Evaluation, program: ShaderProgram, protocol: Protocol, one_sample,
                 curve: dict, curve_times: dict[int, float]) -> dict[int, Supersampled]:
    """The baseline's kind of supersampler at CURVE_SPP (``curve``: their launches, timed in
    the evaluation's rounds, ``curve_times``) and at each compared method's equal cost (those
    not on the curve rendered and timed against ``one_sample``, the 1-spp launch, in rounds of
    their own: the count is known only once the methods are timed); 1 spp and the baseline are
    ``ev``'s own.  Images are kept for the equal-cost counts."""
    n, kind, s = protocol.spp_baseline, protocol.baseline_kind, protocol.settings
    one = ev.times["1spp"]
    equal = {equal_cost_spp(ev.times[m] / one) for m in ev.compared_methods() if m in ev.times}
    truth = ev.images["truth"]
    out = {}
    for spp, method in ((1, "1spp"), (n, ev.baseline)):
        out[spp] = Supersampled(spp, ev.times[method] / one, ev.rmse[method],
                                ev.rmse_per_view[method],
                                image=ev.images[method] if spp in equal else None)
    costs = {m: t / one for m, t in curve_times.items()}
    extra = {m: program.launch_ss(ev.views, m, protocol.seeds["baseline"], s, BASELINES[kind])
             for m in sorted(equal - set(out) - set(curve))}
    if extra:
        timed = time_kernels({0: one_sample} | {m: launch for m, (launch, _) in extra.items()},
                             warmup=1, rounds=protocol.timing_rounds)
        costs |= {m: timed[m].min_s / timed[0].min_s for m in extra}
    for m, (launch, read_back) in (curve | extra).items():
        image = read_back(launch())
        out[m] = Supersampled(m, costs[m], rmse(image, truth), rmse_per_view(image, truth),
                              image=image if m in equal else None)
    for m in equal:  # FLIP where a method is compared with it (the curve is RMSE alone)
        own = {1: "1spp", n: ev.baseline}.get(m)
        flips = (ev.perceptual[own] if own else perceptual.per_view(out[m].image, truth))["flip"]
        out[m].flip, out[m].flip_per_view = float(np.mean(flips)), list(flips)
    return out


@dataclass
class Motion:
    """One camera path's frames (clbl.scene.paths) rendered by every method, with the flicker
    of each against the ground truth's frame-to-frame change (clbl.metrics.temporal)."""

    path: str
    evaluation: Evaluation
    flicker: dict[str, float]

    def metrics(self) -> dict:
        ev = self.evaluation
        return {"frames": len(ev.views), "size": [ev.views[0].width, ev.views[0].height],
                "flicker": self.flicker, "rmse": ev.rmse}


def evaluate_motion(shader: Shader, views, protocol: Protocol = Protocol(),
                    variants: dict[str, ShaderProgram] | None = None,
                    path: str = "") -> Motion:
    """Render the frames ``views`` of a camera path by 1 spp, the baseline, the ground truth and
    ``variants`` (not timed) and score each method's flicker and RMSE."""
    from clbl.metrics.temporal import flicker

    protocol = dataclasses.replace(protocol, compare_baselines=False)
    ev = evaluate(shader, list(views), protocol, timing=False, variants=variants)
    truth = ev.images["truth"]
    return Motion(path, ev, {m: flicker(ev.images[m], truth) for m in ev.rmse})
