"""Batched evaluation: one kernel holds every node subset behind switches
(:func:`clbl.bandlimit.transform.switchable`); a whole population is one
launch whose third dimension is the individual, its node mask and width
coefficients read from a parameter buffer.  Errors are RMSE against the
16-spp *fitting* reference on the training views (never the ground truth)."""

from __future__ import annotations

import time

import numpy as np

from clbl.bandlimit.transform import (Switchable, dataflow_coefficients, moments_coefficients,
                                      switchable)
from clbl.render import RenderSettings, ShaderProgram
from clbl.scene import SEEDS

MAX_BATCH_BYTES = 96 << 20  # device output per launch
#: where a genome's width coefficients may start (``search.widths``): each a function of
#: (root, switchable) giving the full coefficient vector
WIDTH_STARTS = {"dataflow": dataflow_coefficients, "moments": moments_coefficients}


def training_pixels(width: int, height: int, stride: int) -> np.ndarray:
    """Every ``stride``-th pixel in x and y: the search trains at the evaluation
    resolution (widths depend on it) on 1/stride² of the pixels."""
    ys, xs = np.mgrid[0:height:stride, 0:width:stride]
    return (ys * width + xs).ravel().astype(np.int32)


def _row_errors(images: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """RMSE of each individual's (V, n, C) values against the (clamped) reference, scored
    like :mod:`clbl.metrics` (a non-finite reference value is an error of 1 for everyone);
    NaN for an individual with a non-finite value where the reference is finite, which
    the search penalizes as it does any non-finite fitness."""
    ref_ok = np.isfinite(reference)[None]
    ok = np.isfinite(images)
    diff = np.where(ok & ref_ok, np.clip(images, 0, 1) - reference[None], np.float32(1))
    errors = np.sqrt(np.mean(diff.reshape(len(images), -1) ** 2, axis=1))
    errors[~(ok | ~ref_ok).reshape(len(images), -1).all(axis=1)] = np.nan
    return errors


class PopulationEvaluator:
    def __init__(self, shader, views, kernel: str, settings=RenderSettings(), spp_fit: int = 16,
                 stride: int = 1, widths=("dataflow",)):
        self.views, self.settings, self.stride = views, settings, stride
        self._parent = None
        self.pixels = training_pixels(views[0].width, views[0].height, stride)
        unknown = set(widths) - set(WIDTH_STARTS)
        if unknown or not widths:
            raise ValueError(f"search widths must be some of {', '.join(WIDTH_STARTS)}; "
                             f"got {list(widths)}")
        self.sw: Switchable = switchable(shader.root, kernel, moments="moments" in widths)
        start = time.perf_counter()
        self.program = ShaderProgram(self.sw.root)
        self.compile_s = time.perf_counter() - start
        reference = ShaderProgram(shader.root).render_ss(views, spp_fit, SEEDS["fitting"],
                                                         settings)
        v, h, w, c = reference.shape
        self.reference = np.clip(reference.reshape(v, h * w, c)[:, self.pixels], 0, 1)
        # each genome's fit starts from the better of these (genome_errors remembers which)
        self.starts = {name: WIDTH_STARTS[name](shader.root, self.sw) for name in widths}
        self.default_coefficients = next(iter(self.starts.values()))
        self.best_start: dict[tuple, str] = {}
        self.evaluations = 0
        self.device_s = 0.0

    def thinned(self, factor: int) -> "PopulationEvaluator":
        """The same evaluator on every ``factor``-th training pixel in x and y (sharing the
        program; its evaluations count here too)."""
        if factor <= 1:
            return self
        view = self.views[0]
        width = view.width
        xs, ys = self.pixels % width, self.pixels // width
        keep = (xs % (self.stride * factor) == 0) & (ys % (self.stride * factor) == 0)
        other = object.__new__(PopulationEvaluator)
        other.__dict__.update(self.__dict__)
        other.pixels, other.reference = self.pixels[keep], self.reference[:, keep]
        other._parent = self
        return other

    @property
    def size(self) -> int:
        return len(self.sw.sites)

    def errors(self, rows: np.ndarray) -> np.ndarray:
        """RMSE of each parameter row against the fitting reference."""
        rows = np.atleast_2d(np.asarray(rows, np.float32))
        counts = self._parent or self  # a thinned evaluator counts in its parent
        per = self.reference.size * 4
        batch = max(1, MAX_BATCH_BYTES // per)
        out = []
        for start in range(0, len(rows), batch):
            launch, read = self.program.launch_population(self.views, rows[start:start + batch],
                                                          self.pixels, self.settings)
            event = launch()
            images = read(event)
            counts.device_s += (event.profile.end - event.profile.start) * 1e-9
            out.append(_row_errors(images, self.reference))
        counts.evaluations += len(rows)
        return np.concatenate(out)

    def genome_errors(self, genomes, coefficients=None) -> np.ndarray:
        """Each genome's error at ``coefficients``, or at the best of the width starts (one
        launch holds every genome at every start; the winner is remembered per genome)."""
        if coefficients is not None:
            rows = np.array([self.sw.params(g, coefficients[self.size:]) for g in genomes],
                            np.float32)
            return self.errors(rows)
        names = list(self.starts)
        rows = np.array([self.sw.params(g, self.starts[n][self.size:])
                         for g in genomes for n in names], np.float32)
        errors = self.errors(rows).reshape(len(genomes), len(names))
        ranked = np.where(np.isnan(errors), np.inf, errors)
        best = ranked.argmin(axis=1)
        for g, k in zip(genomes, best):
            self.best_start[tuple(g)] = names[k]
        return errors[np.arange(len(genomes)), best]

    def start(self, genome) -> np.ndarray:
        """Where the fit of ``genome`` starts: its best width start (dataflow by default)."""
        name = self.best_start.get(tuple(genome), next(iter(self.starts)))
        return np.array(self.starts[name], np.float64)
