"""Batched evaluation: one kernel holds every node subset behind switches
(:func:`clbl.bandlimit.transform.switchable`); a whole population is one
launch whose third dimension is the individual, its node mask and width
coefficients read from a parameter buffer.  Errors are RMSE against the
16-spp *fitting* reference on the training views (never the ground truth)."""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import ArrayLike

from clbl.bandlimit.transform import (Switchable, dataflow_coefficients, scaled_coefficients,
                                      scaled_models, switchable)
from clbl.bandlimit.widths import (DEFAULT_MODEL_CHOICE, DEFAULT_SEARCH, LOCAL, SCALED,
                                   SEARCHABLE, Width, check_choice)
from clbl.ga.operators import all_genomes
from clbl.metrics.bands import banded_rmse, contrast_losses, octaves
from clbl.render import RenderSettings, ShaderProgram
from clbl.scene import SEEDS

MAX_BATCH_BYTES = 96 << 20  # device output per launch
#: the width models a search may give a replaced node (``search.widths``), each a function of
#: (root, switchable) giving every node's start coefficients under it: the dataflow widths as
#: affine terms in σ, or a scale of 1 on a scaled model's width (widths.Linear)
WIDTH_STARTS = {Width.DATAFLOW: dataflow_coefficients} | {
    name: (lambda root, sw, name=name: scaled_coefficients(root, sw, name)) for name in SCALED}
# the local sampling rule has no width: its block keeps the dataflow start, unfitted, and the
# node's local switch (Switchable.local) is what start() turns on
WIDTH_STARTS[LOCAL] = dataflow_coefficients


#: a fitted width is at most this many times its model's own estimate (docs/method.md §5)
WIDTH_RANGE = 4.0


def fitted_terms(model: str, scaled) -> tuple[int, ...]:
    """Which of a component's coefficients Nelder–Mead fits under ``model``: the dataflow
    width's terms in σ_s and σ_t (c1, c2), or the scale of the model's own term.  Never the
    floor c0: a width that does not vanish with the footprint blurs what the truth shows
    sharp near the camera (a fitted floor made noise flat grey there), and the band-limited
    shader must be the shader itself as the footprint goes to 0 (circles1 at the paper's
    budget had 0.161 of 16 spp with a floor, 0.193 without)."""
    if model == LOCAL:
        return ()
    return (1, 2) if model == Width.DATAFLOW else (3 + tuple(scaled).index(model),)



def training_pixels(width: int, height: int, stride: int) -> np.ndarray:
    """Every ``stride``-th pixel in x and y: the search trains at the evaluation
    resolution (widths depend on it) on 1/stride² of the pixels."""
    ys, xs = np.mgrid[0:height:stride, 0:width:stride]
    return (ys * width + xs).ravel().astype(np.int32)


def _row_errors(images: np.ndarray, reference: np.ndarray, bands: np.ndarray) -> np.ndarray:
    """Each individual's (V, n, C) values against the (clamped) reference: the RMS over
    footprint octaves (``bands``, clbl.metrics.bands) of each octave's RMSE, so that the near
    field, where the pattern shows, weighs as much as the far field, and a flat image cannot
    win by the many far pixels; values scored like :mod:`clbl.metrics` (a non-finite
    reference value is an error of 1 for everyone); NaN for an individual with a non-finite
    value where the reference is finite, which the search penalizes as any non-finite
    fitness."""
    ref_ok = np.isfinite(reference)[None]
    ok = np.isfinite(images)
    diff = np.where(ok & ref_ok, np.clip(images, 0, 1) - reference[None], np.float32(1))
    errors = banded_rmse(np.mean(diff.astype(np.float64) ** 2, axis=-1), bands)
    errors[~(ok | ~ref_ok).reshape(len(images), -1).all(axis=1)] = np.nan
    return errors


class PopulationEvaluator:
    """Scores genomes on the training pixels.  A genome has one bit per candidate (replace it)
    and, when the search has k > 1 width models (``widths``), ⌈log2 k⌉ more bits per candidate
    (after all the replace bits) whose binary number picks the model of a replaced node's width,
    ``widths[code]`` (a code past the last model means ``widths[0]``).  The model bits of a
    node left alone change nothing: genomes are scored by their :meth:`canonical` form, each
    distinct one once."""

    def __init__(self, shader, views, kernel: str, settings=RenderSettings(), spp_fit: int = 16,
                 stride: int = 1, widths=DEFAULT_SEARCH, choice: str = DEFAULT_MODEL_CHOICE):
        self.views, self.settings, self.stride = views, settings, stride
        self._parent: PopulationEvaluator | None = None
        self.pixels = training_pixels(views[0].width, views[0].height, stride)
        widths = tuple(Width.parse(w, SEARCHABLE) if w in SEARCHABLE else w for w in widths)
        if set(widths) - set(WIDTH_STARTS) or not widths or len(set(widths)) != len(widths):
            raise ValueError(f"search widths must be distinct names among "
                             f"{', '.join(WIDTH_STARTS)}; got {list(widths)}")
        check_choice(widths, choice)
        self.widths, self.root, self.choice = widths, shader.root, choice
        self.model_bits = (len(widths) - 1).bit_length()
        self.sw: Switchable = switchable(shader.root, kernel, scaled_models(widths),
                                         sampled=LOCAL in widths)
        start = time.perf_counter()
        self.program = ShaderProgram(self.sw.root)
        self.compile_s = time.perf_counter() - start
        reference = ShaderProgram(shader.root).render_ss(views, spp_fit, SEEDS["fitting"],
                                                         settings)
        v, h, w, c = reference.shape
        self.reference = np.clip(reference.reshape(v, h * w, c)[:, self.pixels], 0, 1)
        self.bands = octaves(views, self.pixels, settings.sigma_px, settings.footprint)
        self._twin = None  # a second fitting reference, rendered when first needed
        self._last_row: tuple = (None, None)  # (a parameter row's bytes, its image): _row_image
        self._shader_root, self._spp_fit = shader.root, spp_fit
        self.starts = {name: np.array(WIDTH_STARTS[name](shader.root, self.sw), np.float64)
                       for name in widths}
        self.scores: dict[tuple, float] = {}  # canonical genome -> error at its start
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
        other.bands = self.bands[:, keep]
        other._parent = self
        other.scores = {}
        other._last_row = (None, None)  # (its image is on the other pixels)
        return other

    @property
    def size(self) -> int:
        """Candidate nodes."""
        return len(self.sw.sites)

    # ---- genomes

    @property
    def genome_length(self) -> int:
        """A replace bit per node, then model bits per node, or once (``choice`` "shader")."""
        return self.size + self.model_bits * (self.size if self.choice == "node" else 1)

    def replaced(self, genome) -> tuple[bool, ...]:
        """The replace bits."""
        return tuple(bool(b) for b in genome[:self.size])

    def _codes(self, genome) -> list[int]:
        """Each candidate's model index (0 for a code past the last model)."""
        n, k = self.size, len(self.widths)
        codes = []
        if self.choice == "shader":  # one code, every node's
            code = sum(int(bool(b)) << j for j, b in enumerate(genome[n:n + self.model_bits]))
            return [code if code < k else 0] * n
        for i in range(n):
            bits = genome[n + i * self.model_bits: n + (i + 1) * self.model_bits]
            code = sum(int(bool(b)) << j for j, b in enumerate(bits))
            codes.append(code if code < k else 0)
        return codes

    def models(self, genome) -> dict[int, str]:
        """Each replaced site's width model (or LOCAL, the local sampling rule)."""
        codes = self._codes(self.canonical(genome))
        return {site: self.widths[c] for site, b, c in
                zip(self.sw.sites, self.replaced(genome), codes) if b}

    def _genome(self, bits, codes) -> tuple[bool, ...]:
        if self.choice == "shader":  # (codes: every node's the same, or 0 where none is set)
            codes = [max(codes, default=0)]
        return tuple(bits) + tuple(bool(c >> j & 1) for c in codes for j in range(self.model_bits))

    def canonical(self, genome) -> tuple[bool, ...]:
        """The genome with the model bits of nodes left alone cleared (and a code past the last
        model, or the local rule on a node it cannot take, written as 0)."""
        bits = self.replaced(genome)
        codes = [c if b and (self.widths[c] != LOCAL or site in self.sw.local) else 0
                 for site, b, c in zip(self.sw.sites, bits, self._codes(genome))]
        return self._genome(bits, codes)

    def space(self) -> tuple[int, object]:
        """How many distinct genomes there are ((k + 1)^n: each node alone or under one of k
        models), and a function listing them (canonical)."""
        n, k = self.size, len(self.widths)
        if k == 1:
            return 2 ** n, lambda: all_genomes(n)
        if self.choice == "shader":  # the shader alone, or a non-empty subset under each model
            def each():
                subsets = [g for g in all_genomes(n) if any(g)]
                return [self._genome([False] * n, [0])] + [
                    self._genome(g, [j] * n) for j in range(k) for g in subsets]
            return 1 + k * (2 ** n - 1), each

        def every():
            out = []
            for i in range((k + 1) ** n):  # per node: 0 alone, 1 + j under widths[j]
                digits = [i // (k + 1) ** p % (k + 1) for p in range(n)]
                out.append(self._genome([d > 0 for d in digits], [max(d - 1, 0) for d in digits]))
            return out
        return (k + 1) ** n, every

    def row(self, genome, x) -> list[float]:
        """The parameter row of ``genome`` with the full coefficient vector ``x``."""
        return self.sw.params(self.replaced(genome), x[self.size:])

    def start(self, genome) -> np.ndarray:
        """Where the fit of ``genome`` starts: each replaced node's block from its model's
        start (the first model's for nodes left alone)."""
        x = self.starts[self.widths[0]].copy()
        for site, model in self.models(genome).items():
            base, count = self.sw.slots[site], self.sw.sizes[site]
            x[base: base + count] = self.starts[model][base: base + count]
            if model == LOCAL and site in self.sw.local:
                x[self.sw.local[site]] = 1.0
        return x

    def free(self, genome) -> np.ndarray:
        """Indices of the coefficients Nelder–Mead fits for ``genome``: those of its replaced
        nodes that show in the shader (not those subsumed by a replaced piecewise
        subprogram), under each node's model (FITTED_TERMS)."""

        return np.array([i for block in self._fitted(genome) for i in block], dtype=int)

    def _fitted(self, genome) -> list[list[int]]:
        """The fitted coefficient indices of ``genome``, one list per component of a copy of a
        live replaced node (in free()'s order)."""
        from clbl.bandlimit.transform import live_sites

        models = self.models(genome)
        k = self.sw.stride
        blocks = []
        for site in live_sites(self.root, list(models)):
            base, count = self.sw.slots[site], self.sw.sizes[site]
            terms = fitted_terms(models[site], self.sw.scaled)
            blocks += [[base + c + t for t in terms] for c in range(0, count, k)]
        return blocks

    def bounds(self, genome, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of free(genome): each coefficient between 0 and WIDTH_RANGE times
        its component's largest start term (a dataflow width's larger axis term, which the
        other axis may reach under a rotated view; a scaled model's 1), so that no fitted
        width grows past WIDTH_RANGE times its model's estimate."""
        upper = [WIDTH_RANGE * max(abs(x0[i]) for i in block) for block in self._fitted(genome)
                 for _ in block]
        return np.zeros(len(upper)), np.array(upper, np.float64)

    # ---- scoring

    def errors(self, rows: ArrayLike) -> np.ndarray:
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
            out.append(_row_errors(images, self.reference, self.bands))
        counts.evaluations += len(rows)
        return np.concatenate(out)

    def contrast_losses(self, row, against=None) -> list[dict]:
        """The footprint octaves where the parameter row's shader has lost the contrast the
        fitting reference keeps (clbl.metrics.bands.contrast_losses); with ``against``,
        another row, only those where it is also further from the reference than that row's
        shader is."""
        rows = [row] if against is None else [row, against]
        launch, read = self.program.launch_population(
            self.views, np.asarray(rows, np.float32), self.pixels, self.settings)
        images = read(launch())
        return contrast_losses(images[0], self.reference, self.bands, self.twin(),
                               None if against is None else images[1])

    def program_error(self, root) -> float:
        """The fitting error (errors' banded RMSE against the fitting reference) of another
        program of the shader, rendered once per pixel on the training views."""
        return self.program_scores(root)[0]

    def program_scores(self, root, against=None) -> tuple[float, list[dict]]:
        """(fitting error, contrast losses) of another program of the shader, rendered once
        per pixel on the training views: the losses as :meth:`contrast_losses` finds them,
        against the parameter row ``against`` (none where it is None)."""
        return self.program_rows_scores(root, np.zeros((1, 1), np.float32), against)[0]

    def program_rows_scores(self, root, rows, against=None) -> list[tuple[float, list[dict]]]:
        """:meth:`program_scores` of ``root`` at each of its parameter ``rows`` (its Param
        nodes' values), in one launch of one kernel."""
        # (on the training pixels alone: a fallback's points cost a 16-point shader each, and
        # the rest of the views' pixels are 8 in 9 at the quick preset's stride)
        launch, read = ShaderProgram(root).launch_population(
            self.views, np.asarray(rows, np.float32), self.pixels, self.settings)
        images = read(launch())
        errors = _row_errors(images, self.reference, self.bands)
        if against is None:
            return [(float(e), []) for e in errors]
        itself = self._row_image(against)
        return [(float(e), contrast_losses(values, self.reference, self.bands, self.twin(),
                                           itself)) for e, values in zip(errors, images)]

    def _row_image(self, row) -> np.ndarray:
        """The image of one parameter row on the training pixels, the last one remembered (a
        search's fallback compares every candidate with the same row: the shader itself)."""
        key = np.asarray(row, np.float32).tobytes()
        if self._last_row[0] != key:
            launch, read = self.program.launch_population(
                self.views, np.asarray([row], np.float32), self.pixels, self.settings)
            self._last_row = (key, read(launch())[0])
        return np.asarray(self._last_row[1])

    @property
    def spp_fit(self) -> int:
        """The fitting reference's samples per pixel."""
        return self._spp_fit

    def sixteen_error(self) -> float:
        """The fitting error that the baseline's own quality scores: that of the twin
        reference, the same supersampler with other samples (so a genome at or below it is as
        close to the shader's blur as supersampling at the fitting reference's samples is)."""
        return float(_row_errors(self.twin()[None], self.reference, self.bands)[0])

    def twin(self) -> np.ndarray:
        """The fitting reference rendered again with other samples: the two differ by their
        sampling noise alone (which contrast_losses tells from the pattern)."""
        parent = self._parent or self
        if parent._twin is None:
            v = len(parent.views)
            image = ShaderProgram(parent._shader_root).render_ss(
                parent.views, parent._spp_fit, SEEDS["fitting_twin"], parent.settings)
            parent._twin = np.clip(image.reshape(v, -1, image.shape[-1])[:, parent.pixels], 0, 1)
        if self._parent is None:
            return parent._twin
        return parent._twin[:, np.isin(parent.pixels, self.pixels)]

    def genome_errors(self, genomes) -> np.ndarray:
        """Each genome's error at its start coefficients (one launch for all the distinct
        canonical genomes not scored before)."""
        keys = [self.canonical(g) for g in genomes]
        new = list(dict.fromkeys(k for k in keys if k not in self.scores))
        if new:
            rows = np.array([self.row(k, self.start(k)) for k in new], np.float32)
            self.scores.update(zip(new, self.errors(rows)))
        return np.array([self.scores[k] for k in keys], np.float64)
