"""The whole-shader transform: replace a chosen set of candidate nodes by their
band-limited versions (docs/method.md section 4).

- Replaced builtin calls and squares go through the rule table with the width
  of their argument from a width model, measured on the original shader.
- A select whose condition is a replaced comparison becomes a step-merged
  blend ``then·s + otherwise·(1 − s)`` with s the band-limited step.
- A recognized piecewise subprogram (:class:`clbl.ir.nodes.Piecewise`, from
  clbl.bandlimit.recognize) becomes the exact blur of its form, each atom with
  its own width.
- Linear combinations stay linear and separable products are products of
  band-limited factors: nothing to do, since each factor's own nodes are
  replaced with their own widths.  Loops were unrolled by elaboration.

The result keeps the original inputs plus ``sigma`` (σ_s, σ_t) and, for the
linear width model, ``params``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from clbl.bandlimit import cells, lattice, local
from clbl.bandlimit.cells import is_cells
from clbl.bandlimit.models import width_model
from clbl.bandlimit.primitives import FLT_MAX, TINY_W
from clbl.bandlimit.pulses import pulse
from clbl.bandlimit.recognize import emit
from clbl.bandlimit.rules import RULES, Options, prim
from clbl.bandlimit.widths import Dataflow, DEFAULT_WIDTHS, Linear, SCALED
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.canonical import intern
from clbl.ir.evaluate import evaluate_ir
from clbl.ir.make import make_op
from clbl.ir.mapper import IdentityMapper, depending, input_names, reachable, walk
from clbl.ir.normal_forms import Keys
from clbl.lang import types as T
from clbl.scene import inputs as registry
from clbl.scene.inputs import PER_PIXEL



COMPARISONS = {"lt", "le", "gt", "ge"}


def _has_sites(nodes) -> bool:
    return any(getattr(e, "site", None) is not None for n in nodes for e in walk(n))


def outside_bodies(root: N.Expr) -> list[N.Expr]:
    """The nodes of ``root`` reachable without entering the body of an exact piecewise
    subprogram: one whose atoms hold no candidates (uv.s, length(uv)), so that its blur is
    the exact one.  A subprogram of atoms that are themselves band-limited (a colour ramp of
    an fBm) is an approximation, and its inner nodes stay alternatives to it."""
    return reachable(root, lambda e: e.atoms if isinstance(e, N.Piecewise) and not _has_sites(
        e.atoms) else e.children())


def candidates(root: N.Expr, inner: bool = False) -> dict[int, str]:
    """The candidates of ``root``: site → builtin name ('sq' squares, 'cmp' comparisons,
    'piecewise' recognized subprograms, 'cells' cell functions).  An exact recognized subprogram is the one candidate
    of its region (``outside_bodies``): the nodes inside it are one spelling's decomposition of
    the same function, and offering them would make the search's space, and its result,
    depend on the spelling.  ``inner`` also lists those (replaceable by explicit ids)."""
    nodes = walk(root) if inner else outside_bodies(root)
    # a node of the frame's values alone (time, uniforms) is one value per frame: no aliasing
    varies = depending(root, lambda e: isinstance(e, N.Input) and e.name in PER_PIXEL)
    found = {}
    for e in nodes:
        site = getattr(e, "site", None)
        if site is None or id(e) not in varies:
            continue
        if isinstance(e, N.Piecewise):
            found[site] = "cells" if is_cells(e) else "piecewise"
        elif isinstance(e, N.Call) and e.fn in RULES:
            found[site] = e.fn
        elif isinstance(e, N.Op) and e.op == "mul":
            found[site] = "sq"
    for e in nodes:  # a comparison is replaceable where it decides a float select
        c = getattr(e, "cond", None)
        if (isinstance(e, N.Select) and T.is_float(e.ty) and isinstance(c, N.Op)
                and c.op in COMPARISONS and c.site is not None and id(c) in varies):
            found[c.site] = "cmp"
    return dict(sorted(found.items()))


def live_sites(root: N.Expr, chosen) -> list[int]:
    """The sites of ``chosen`` whose replacement shows in the band-limited shader: a site whose
    nodes all lie inside the bodies of chosen piecewise subprograms is subsumed by them."""
    chosen = set(chosen)
    reached, stack, seen = set(), [root], set()
    while stack:
        e = stack.pop()
        if id(e) in seen:
            continue
        seen.add(id(e))
        site = getattr(e, "site", None)
        if site is not None:
            reached.add(site)
        if isinstance(e, N.Piecewise) and e.site in chosen:
            stack.extend(e.atoms)  # its body is replaced as a whole
        else:
            stack.extend(e.children())
    return sorted(chosen & reached)


def faithful(blurred: N.Expr, body: N.Expr, widths) -> N.Expr:
    """A recognized subprogram's exact blur, faithful by construction (docs/method.md §4):
    where every width is at most TINY_W (the footprint gone to 0) it is the subprogram itself,
    whose float32 value the form's polynomials need not reproduce (a hash's polynomial,
    rearranged, rounds otherwise); and where the blur overflows (a polynomial evaluated far
    from its breakpoints) it keeps the subprogram's value, so that no exact blur makes NaN or
    infinity where the shader computes a number.  (A primitive's rule takes its point value
    at such widths itself, and its forms are bounded.)"""
    sharp = None
    for w in widths:
        for i in range(T.size(w.ty)):
            c = B.cmp("le", B.component(w, i), B.f(TINY_W))
            sharp = c if sharp is None else make_op("and", (sharp, c), "bool")
    finite = B.cmp("le", B.call("abs", blurred), B.f(FLT_MAX))
    keep = finite if sharp is None else make_op("and", (make_op("not", (sharp,), "bool"),
                                                        finite), "bool")
    return B.select(keep, blurred, body)


def width_arguments(e: N.Expr) -> tuple[N.Expr, ...]:
    """The expressions whose widths a candidate node's replacement needs (measured on the
    original shader): a rule's argument, or every atom of a piecewise subprogram."""
    if isinstance(e, N.Piecewise):
        return e.atoms
    if isinstance(e, N.Call):
        return (RULES[e.fn].argument(e.args),)
    assert isinstance(e, N.Op), "a candidate node is a Piecewise, a Call or an Op"
    if e.op == "mul":
        return (e.args[0],)
    found = pulse(e)  # a pulse train of a frame value: its sawtooths' argument
    if found:
        return (found[0],)
    a, b = e.args  # a comparison: the step is taken of g, true where g >= 0
    return (B.sub(a, b) if e.op in ("gt", "ge") else B.sub(b, a),)


def linear_layout(root: N.Expr, sites, stride: int = 3) -> dict[tuple, int]:
    """(site, width argument) → first coefficient index: each site's copies (unrolled loops)
    and atoms in one contiguous block, sites in search_order, copies in walk order;
    ``stride`` coefficients per component (3 plus one per scaled model, widths.Linear)."""
    sites = search_order(root, set(sites))
    copies: dict[int, list] = {s: [] for s in sites}
    for e in walk(root):
        site = getattr(e, "site", None)
        if site in copies:
            for g in width_arguments(e):
                if g not in copies[site]:
                    copies[site].append(g)
    layout, base = {}, 0
    for site in sites:
        for g in copies[site]:
            layout[(site, g)] = base
            base += stride * T.size(g.ty)
    return layout


def _site_spans(layout: dict[tuple, int], stride: int = 3) -> dict[int, tuple[int, int]]:
    """site → (first index, coefficient count) of its block in ``layout``."""
    spans: dict[int, tuple[int, int]] = {}
    for (site, g), base in layout.items():
        first, count = spans.get(site, (base, 0))
        spans[site] = (min(first, base), count + stride * T.size(g.ty))
    return spans


class BandLimit(IdentityMapper):
    """Replaces the nodes of ``replace``.  With ``switches`` (site → params index) every
    replaced node instead becomes ``params[i] > 0.5 ? band-limited : original``, so one
    kernel serves a whole population of node subsets (clbl.ga)."""

    def __init__(self, replace: set[int], widths, options: Options, switches=None,
                 samples=None, local_switches=None):
        super().__init__()
        self.replace, self.widths, self.options = replace, widths, options
        self.switches = switches or {}
        # site -> k: the replaced nodes that take the local sampling rule, at k points
        self.samples: dict[int, int] = dict(samples or {})
        # site -> params index: with switches, a replaced node whose switch is on takes the
        # local sampling rule at local.SEARCH_SAMPLES points instead of its closed form
        self.local_switches: dict[int, int] = dict(local_switches or {})
        self.steps: dict[int, N.Expr] = {}  # one band-limited step per replaced condition
        # the curvature model leaves out the curvature of nodes replaced by their own rules
        # (widths.Curvature.replaced): with switches, of those whose switch is on
        for model in (widths, *getattr(widths, "scaled", ())):
            if hasattr(model, "replaced"):
                model.replaced = dict(self.switches) if self.switches else set(replace)

    def _switched(self, site, replaced, original, node: N.Expr):
        """The replacement of the candidate ``node`` (as written): its closed form
        ``replaced``, or the local sampling rule where its site takes it; behind the switches
        of a switchable shader (``original`` where the node is left alone)."""
        k = self.samples.get(site)
        if k is not None and local.can_sample(node):
            replaced = local.sampled(node, k, self.options.kernel)
        index = self.switches.get(site)
        if index is None:
            return replaced
        out = B.select(B.cmp("gt", N.Param(index), B.f(0.5)), replaced, original)
        flag = self.local_switches.get(site)
        if flag is not None:
            sampled = local.sampled(node, local.SEARCH_SAMPLES, self.options.kernel)
            out = B.select(B.cmp("gt", N.Param(flag), B.f(0.5)), sampled, out)
        return out

    def _at_means(self, site: int, g: N.Expr, originals, args) -> tuple:
        """The (transformed) arguments ``args`` of a replaced node, each moved to its mean over
        the footprint where the width model says how far (the curvature model's ½ tr(H Σ) of
        the ``originals``, widths.Curvature.shift); unchanged under the other models."""
        shift = getattr(self.widths, "shift", None)
        if shift is None:
            return tuple(args)
        out = []
        for a, t in zip(originals, args):
            d = shift(site, g, a)
            out.append(t if B.is_zero(d) else B.add(t, B.broadcast(d, t.ty)))
        return tuple(out)

    def map_Call(self, e):
        args = self._tuple(e.args)
        if e.site not in self.replace or e.fn not in RULES:
            return self._rebuild(e, args=args)
        rule = RULES[e.fn]
        (g,) = width_arguments(e)
        w = self.widths.width(e.site, g)
        moved = self._at_means(e.site, g, e.args, args)
        return self._switched(e.site, rule.apply(moved, w, self.options),
                              self._rebuild(e, args=args), e)

    def map_Op(self, e):
        args = self._tuple(e.args)
        if e.site in self.replace and e.op == "mul":
            w = self.widths.width(e.site, e.args[0])
            moved = self._at_means(e.site, e.args[0], e.args, args)
            return self._switched(e.site, RULES["sq"].apply(moved, w, self.options),
                                  self._rebuild(e, args=args), e)
        return self._rebuild(e, args=args)

    def map_Select(self, e):
        c = e.cond
        if not (isinstance(c, N.Op) and c.op in COMPARISONS and c.site in self.replace):
            return super().map_Select(e)
        s = self.steps.get(id(c))
        if s is None:
            a, b = c.args
            (g,) = width_arguments(c)  # g, true where g >= 0
            w = self.widths.width(c.site, g)
            found = pulse(c)
            if found:
                s = self._pulse(*found, w, c.site)
            else:
                ta, tb = self._at_means(c.site, g, (a, b), (self(a), self(b)))
                s = prim("step0", B.sub(ta, tb) if c.op in ("gt", "ge") else B.sub(tb, ta), w,
                         self.options)
            self.steps[id(c)] = s
        then, other = self(e.then), self(e.otherwise)
        blend = B.add(B.mul(then, s), B.mul(other, B.sub(B.ONE, s)))
        return self._switched(c.site, blend, self._rebuild(e, cond=self(c), then=then,
                                                           otherwise=other), e)


    def _pulse(self, g: N.Expr, d: N.Expr, above: bool, w: N.Expr, site: int) -> N.Expr:
        """The blur of [fract(g) ≥ d] (``above``) or of [d ≥ fract(g)], d a frame value
        (:func:`pulse`): sawtooth blurs of g and g − d with g's width."""
        dc = B.call("clamp", self(d), B.f(0.0), B.f(1.0))
        (g,) = self._at_means(site, g, (g,), (self(g),))
        saw = B.sub(prim("fract", g, w, self.options),
                    prim("fract", B.sub(g, dc), w, self.options))
        high = B.add(B.sub(B.ONE, dc), saw)
        return high if above else B.sub(B.ONE, high)

    def map_Piecewise(self, e):
        atoms, body = self._tuple(e.atoms), self(e.body)
        kept = self._rebuild(e, atoms=atoms, body=body)
        if e.site not in self.replace:
            return kept
        widths = [self.widths.width(e.site, a) for a in e.atoms]
        atoms = tuple(self._at_means(e.site, a, (a,), (t,))[0] for a, t in zip(e.atoms, atoms))
        if is_cells(e):
            blurred = cells.emit(e, atoms, widths, lambda g, w: prim("step0", g, w, self.options))
            return self._switched(e.site, faithful(blurred, e.body, widths), kept, e)
        # (where sharp, the subprogram as written: the sites inside it do nothing once it is
        # replaced, the band-limited shader the same with them or without)
        blurred = faithful(emit(e.form, atoms, widths, self.options.kernel, e.atoms), e.body,
                           widths)
        return self._switched(e.site, blurred, kept, e)


def _guarded(out: N.Expr, root: N.Expr) -> N.Expr:
    """The band-limited shader ``out`` of ``root``, falling back to ``root`` itself wherever a
    component comes out not finite: far from the camera a polynomial rule of a wide width can
    overflow (webgl-noise's simplex reached 1e24 and made inf and NaN on a thousand pixels the
    shader itself draws finite); there the pixel is point-sampled instead."""
    return out if out is root else N.Guard(out, root, out.ty)


def _finished(out: N.Expr, root: N.Expr, sampled: bool) -> N.Expr:
    """A band-limited ``out`` of ``root`` interned, its nodes under the local rule at the same
    points one loop where some are (``sampled``), and guarded by ``root``."""
    out = intern(out)
    return _guarded(local.sampled_together(out) if sampled else out, root)


@dataclass(frozen=True)
class Transformed:
    root: N.Expr
    replaced: tuple[int, ...]
    param_count: int  # number of ``params`` the linear width model reads


def bandlimit(root: N.Expr, replace, kernel: str,
              widths: str = DEFAULT_WIDTHS, samples: int | dict | None = None) -> Transformed:
    """Band-limit ``root``: ``replace`` is 'all', 'none' or an iterable of site ids.
    ``samples``: the replaced nodes that take the local sampling rule instead of their closed
    form (clbl.bandlimit.local), as site -> k, or k for every replaced node; a node that reads
    a per-pixel input other than uv keeps its closed form."""
    sites = candidates(root)
    if replace == "all":
        chosen = set(sites)
    elif replace == "none":
        chosen = set()
    else:
        chosen = set(replace)
        unknown = chosen - set(candidates(root, inner=True))
        if unknown:
            raise ValueError(f"no candidate node(s) {sorted(unknown)}; candidates: "
                             + ", ".join(f"{i} ({n})" for i, n in sites.items()))
    if isinstance(samples, int) and not isinstance(samples, bool):
        samples = {site: samples for site in chosen}
    table = samples or {}
    if not isinstance(table, dict):  # (samples=True: neither a count nor a table)
        raise TypeError(f"samples: expected a count or site -> count, got {samples!r}")
    for k in table.values():
        local.pattern(k, kernel)  # (a count out of range is refused here, by name)
    model = width_model(widths, kernel)
    out = _finished(BandLimit(chosen, model, Options(kernel), samples=samples)(root), root,
                    bool(table))
    count = model.count if isinstance(model, Linear) else 0
    return Transformed(out, tuple(sorted(chosen)), count)


def sampled_shader(root: N.Expr, k: int, kernel: str) -> Transformed:
    """The whole shader by the local sampling rule at k points: the fallback of a search whose
    closed forms fall short of supersampling or of one sample (clbl.ga.search)."""
    _check_samplable(root)
    return Transformed(intern(local.sampled(root, k, kernel)), (), 0)


def _check_samplable(root: N.Expr) -> None:
    if not local.can_sample(root):
        raise ValueError("the shader reads a per-pixel input other than uv: the local sampling "
                         "rule cannot move it")


def cell_shader(root: N.Expr, kernel: str) -> Transformed:
    """The shader with each lattice of cells it draws under the cell rule
    (clbl.bandlimit.lattice): the search's other fallback, for noise and cells."""
    out = lattice.cell_shader(root, kernel)
    if out is None:
        raise ValueError("the shader draws no lattice of cells the cell rule can take (a floor "
                         "or fract of a coordinate, in a part that reads no per-pixel input "
                         "but uv)")
    return Transformed(intern(out), (), 0)


def faded_shader(root: N.Expr, k: int, kernel: str, fade: float | N.Expr = 1.0
                 ) -> Transformed:
    """The whole shader by the local sampling rule at k points, faded to its measured mean
    beyond three cells of its lattice under the footprint scaled by ``fade`` (a float of the
    program where it is an IR node: clbl.bandlimit.lattice.faded)."""
    _check_samplable(root)
    out = lattice.faded(root, k, kernel, fade)
    if out is None:
        raise ValueError("the shader draws no lattice of cells whose mean can be measured")
    return Transformed(intern(out), (), 0)


def can_split(result: N.Expr) -> bool:
    """Whether :func:`split_shader` takes ``result``: it moves through uv alone and reads the
    footprint (a result that reads none, split, would be the local sampling rule)."""
    return local.can_sample(result) and "sigma" in input_names(result)


def split_shader(result: N.Expr, k: int, kernel: str) -> Transformed:
    """A band-limited shader ``result`` split between k points of each pixel's footprint and
    its own closed forms under the rest of it (clbl.bandlimit.local.split)."""
    _check_samplable(result)
    if "sigma" not in input_names(result):
        raise ValueError("the result replaces no node (it does not read the footprint): "
                         "splitting it is the local sampling rule")
    return Transformed(intern(local.split(result, k, kernel)), (), 0)


#: the whole-shader rules a search falls back to (clbl.ga.search): name → its shader, of the
#: shader itself, or for those in OF_RESULT, of the searched result
FALLBACK_RULES = {"local": sampled_shader, "faded": faded_shader,
                  "cells": lambda root, k, kernel: cell_shader(root, kernel),
                  "split": split_shader}
OF_RESULT = frozenset({"split"})


def fallback_shader(root: N.Expr, rule: str, k: int | None, kernel: str,
                    result: N.Expr | None = None, fade: float | N.Expr = 1.0) -> Transformed:
    """The shader ``root`` under fallback ``rule`` (``k``: the local rule's points; ``fade``:
    the faded rule's scale of the footprint its far field is taken under); a rule of
    OF_RESULT takes the band-limited ``result`` instead."""
    if rule not in FALLBACK_RULES:
        raise ValueError(f"unknown fallback rule {rule!r}; known: {', '.join(FALLBACK_RULES)}")
    if rule == "faded":
        if k is None:
            raise ValueError("the faded rule takes a number of points")
        return faded_shader(root, k, kernel, fade)
    if isinstance(fade, N.Expr) or fade != 1.0:
        raise ValueError(f"only the faded rule takes a fade scale, not the {rule} rule")
    if rule in OF_RESULT:
        if result is None:
            raise ValueError(f"the {rule} rule takes a band-limited result, and none was given")
        root = result
    return FALLBACK_RULES[rule](root, k, kernel)


def describe_fallback(rule: str, k: int | None, fade: float = 1.0) -> str:
    """What the shader under a fallback rule is, in words."""
    if rule == "cells":
        return ("the shader integrated cell by cell over each pixel's footprint on the "
                "lattices it draws (the cell rule)")
    if rule == "faded":
        scaled = "" if fade == 1.0 else f" taken {fade:g} times as wide"
        return (f"the shader sampled at {k} points of each pixel's footprint and faded to its "
                f"mean beyond three cells of its lattice under the footprint{scaled} (the local "
                "sampling rule with the cell rule's far field)")
    if rule == "split":
        return (f"the searched result at {k} points of each pixel's footprint, each band-limited "
                f"under the rest of it (the split rule: the points carry "
                f"{local.split_share(k or 2):.0%} of the footprint's variance)")
    return f"the shader sampled at {k} points of each pixel's footprint (the local sampling rule)"


@dataclass(frozen=True)
class Switchable:
    """Every candidate replaced behind a switch: ``params`` = [masks..., coefficients...]."""

    root: N.Expr
    sites: tuple[int, ...]
    slots: dict[int, int]  # site -> first coefficient index of its block
    sizes: dict[int, int]  # site -> coefficients in its block (stride per component and copy)
    param_count: int
    scaled: tuple[str, ...] = ()  # the models whose widths are scaled terms (widths.Linear)
    # site -> params index of the switch that gives it the local sampling rule instead of its
    # closed form (the sites whose nodes read no per-pixel input but uv), after the widths
    local: dict[int, int] = field(default_factory=dict)

    @property
    def stride(self) -> int:
        """Coefficients per component: c0, c1, c2 and one per scaled model."""
        return 3 + len(self.scaled)

    def params(self, genome, coefficients) -> list[float]:
        if len(genome) != len(self.sites):
            raise ValueError(f"a genome has one bit per candidate ({len(self.sites)}), "
                             f"not {len(genome)}")
        return [float(bit) for bit in genome] + list(coefficients)


def search_order(root: N.Expr, sites) -> tuple[int, ...]:
    """Candidate sites in an order of their nodes' structure, site numbers left out (then by
    site): source positions differ between spellings, and the genome's bits and the fitted
    coefficients follow this order, so one shader spelled two ways searches alike."""
    keys = Keys(sites=False)
    first = {}
    for e in walk(root):
        site = getattr(e, "site", None)
        if site in sites and site not in first:
            first[site] = keys(e)
    return tuple(sorted(sites, key=lambda s: (first.get(s, ""), s)))


def scaled_models(widths) -> tuple[str, ...]:
    """The models among ``widths`` that the search's Linear widths scale, in term order."""
    return tuple(m for m in SCALED if m in widths)


def _linear(root: N.Expr, layout, kernel: str, scaled=(), offset: int = 0,
            values=None) -> Linear:
    return Linear(offset=offset, layout=layout, values=values,
                  scaled=[width_model(m, kernel) for m in scaled])


#: the nodes the search kernel's sampled copies may add, in units of the shader's own nodes
SAMPLED_BUDGET = 2.0


def samplable_sites(root: N.Expr, sites) -> list[int]:
    """The sites among ``sites`` (a sequence, search order) every node of which the local
    sampling rule can take (it reads no per-pixel input but uv: local.can_sample), the
    smallest subprograms first while their copies stay within SAMPLED_BUDGET times the
    shader's nodes (an fBm's colour ramp over the whole noise, whose copy is the whole shader
    again, is what the search's fallback does for the whole shader anyway)."""
    nodes: dict[int, list] = {}
    for e in walk(root):
        site = getattr(e, "site", None)
        if site is not None and site in sites and (not isinstance(e, N.Op) or e.op == "mul"):
            nodes.setdefault(site, []).append(e)
    for e in walk(root):  # a comparison site's node is the select it decides
        if isinstance(e, N.Select):
            site = getattr(e.cond, "site", None)
            if site is not None and site in sites:
                nodes.setdefault(site, []).append(e)
    ok = [s for s in sites if nodes.get(s) and all(local.can_sample(e) for e in nodes[s])]
    # each sampled copy adds its subprogram to the one search kernel, and nested sites add the
    # same nodes again: the smallest subprograms first, within SAMPLED_BUDGET times the shader
    sizes = {s: sum(len(walk(e)) for e in nodes[s]) for s in ok}
    budget, used, kept = SAMPLED_BUDGET * len(walk(root)), 0, set()
    for site in sorted(ok, key=lambda s: (sizes[s], sites.index(s))):
        if used + sizes[site] > budget:
            break
        kept.add(site)
        used += sizes[site]
    return [s for s in ok if s in kept]


def switchable(root: N.Expr, kernel: str, scaled=(), sampled: bool = False
               ) -> Switchable:
    """One shader holding every subset of replaced nodes, with linear widths (plus a scaled
    term per model in ``scaled``, scaled_models' order); with ``sampled``, each node the local
    sampling rule can take has one more switch that gives it the rule instead."""
    sites = search_order(root, candidates(root))
    switches = {site: i for i, site in enumerate(sites)}
    scaled = tuple(scaled)
    stride = 3 + len(scaled)
    layout = linear_layout(root, sites, stride)
    model = _linear(root, layout, kernel, scaled, offset=len(sites))
    count = model.offset + model.count
    flags = {site: count + i for i, site in enumerate(samplable_sites(root, list(sites)))
             } if sampled else {}
    # (a population's sampled nodes stay apart: each behind its own switch)
    out = _finished(BandLimit(set(sites), model, Options(kernel), switches,
                              local_switches=flags)(root), root, False)
    spans = _site_spans(layout, stride)
    slots = {site: model.offset + first for site, (first, _) in spans.items()}
    sizes = {site: count for site, (_, count) in spans.items()}
    return Switchable(out, sites, slots, sizes, count + len(flags), scaled, flags)


def sampled_sites(genome, sw: Switchable, params) -> dict[int, int]:
    """The chosen sites whose local-rule switch is on in ``params``: site -> its points."""
    return {site: local.SEARCH_SAMPLES for site, bit in zip(sw.sites, genome)
            if bit and site in sw.local and params[sw.local[site]] > 0.5}


def specialize(root: N.Expr, genome, sw: Switchable, params, kernel: str) -> Transformed:
    """The final shader of a search: only the chosen nodes replaced (no switches,
    no dead branches), their fitted width coefficients baked in as constants, and the local
    sampling rule where its switch is on."""
    chosen = [site for site, bit in zip(sw.sites, genome) if bit]
    coefficients = {site: list(params[sw.slots[site]: sw.slots[site] + sw.sizes[site]])
                    for site in chosen}
    return fitted(root, chosen, kernel, coefficients, scaled=sw.scaled,
                  samples=sampled_sites(genome, sw, params))


def fitted(root: N.Expr, chosen, kernel: str, coefficients: dict[int, list[float]],
           scaled=(), samples=None) -> Transformed:
    """``root`` with ``chosen`` replaced, widths w = |c0 + c1·σ_s + c2·σ_t + Σ c_{3+j}·m_j(g)|
    (m_j the widths of the ``scaled`` models) from ``coefficients`` (site → its block: 3 plus
    one per scaled model, per component of each copy, linear_layout's order) as constants;
    ``samples`` (site → k): the chosen sites that take the local sampling rule instead."""
    chosen = sorted(set(chosen))
    scaled = tuple(scaled)
    stride = 3 + len(scaled)
    layout = linear_layout(root, chosen, stride)
    values = [0.0] * sum(stride * T.size(arg.ty) for _, arg in layout)
    for site, (first, count) in _site_spans(layout, stride).items():
        block = [float(v) for v in coefficients[site]]
        if len(block) != count:
            raise ValueError(f"site {site} takes {count} width coefficients, not {len(block)}")
        values[first: first + count] = block
    model = _linear(root, layout, kernel, scaled, values=values)
    out = BandLimit(set(chosen), model, Options(kernel), samples=samples)(root)
    return Transformed(_finished(out, root, bool(samples)), tuple(chosen), 0)


def coefficient_count(root: N.Expr, site: int, stride: int = 3) -> int:
    """Width coefficients of a site: ``stride`` (3 plus one per scaled model) per component of
    each of its copies."""
    layout = linear_layout(root, [site], stride)
    if not layout:
        raise KeyError(site)
    return _site_spans(layout, stride)[site][1]


def dataflow_coefficients(root: N.Expr, sw: Switchable) -> list[float]:
    """Linear-width coefficients (c0, c1, c2 per component, and 0 for the scaled terms)
    that reproduce the paper's dataflow widths, read off by evaluating them at σ = 0, (1, 0),
    (0, 1)."""
    import numpy as np

    values = [0.0] * sw.param_count
    model = Dataflow()
    # every input 0, the footprint at σ = 0, (1, 0), (0, 1)
    inputs = {name: np.zeros((3,) if registry.size(name) == 1 else (3, registry.size(name)),
                             np.float32) for name in registry.TYPES}
    inputs["sigma"] = np.array([[0, 0], [1, 0], [0, 1]], np.float32)
    k = sw.stride
    layout = linear_layout(root, sw.sites, k)
    offset = len(sw.sites)
    for (site, arg), base in layout.items():
        w = np.asarray(evaluate_ir(model.width(site, arg), inputs), np.float64).reshape(3, -1)
        n = T.size(arg.ty)
        if w.shape[1] == 1 and n > 1:
            w = np.repeat(w, n, axis=1)
        for i in range(w.shape[1]):
            at = offset + base + k * i
            values[at: at + 3] = [w[0, i], w[1, i] - w[0, i], w[2, i] - w[0, i]]
    return values


def scaled_coefficients(root: N.Expr, sw: Switchable, name: str) -> list[float]:
    """Coefficients giving every node the width of the scaled model ``name`` (its term 1, the
    rest 0)."""
    if name not in sw.scaled:
        raise ValueError(f"the switchable shader has no {name} term (switchable(scaled=...))")
    k, term = sw.stride, 3 + sw.scaled.index(name)
    values = [0.0] * sw.param_count
    for (site, arg), base in linear_layout(root, sw.sites, k).items():
        for i in range(T.size(arg.ty)):
            values[len(sw.sites) + base + k * i + term] = 1.0
    return values
