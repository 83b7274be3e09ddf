"""The recognition pass: forms of the canonical IR's nodes (clbl.bandlimit.forms), maximal
piecewise subprograms wrapped in :class:`clbl.ir.nodes.Piecewise` candidates, and the exact
blur a wrapped node is replaced by.

One table maps each IR operation to its rule on forms (``RULES``, keyed by builtin or
operator name); a node without a rule, or whose rule leaves the class, is an atom.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable

from clbl.bandlimit.pulses import pulse
from clbl.bandlimit import cross
from clbl.bandlimit import forms as F
from clbl.bandlimit import piecewise as pw
from clbl.bandlimit import pwblur
from clbl.bandlimit.widths import Dataflow
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.evaluate import evaluate_ir, node_values
from clbl.ir.mapper import depending, walk, with_children
from clbl.ir.normal_forms import COMPARE, Keys
from clbl.scene import inputs as registry
from clbl.scene.inputs import PER_PIXEL


def _const(f: F.Form) -> float:
    v = f.const_value()
    if v is None:
        raise pw.Unsupported("needs a constant")
    return v


def _divide(a, b):
    c = _const(b)
    if c == 0.0:
        raise pw.Unsupported("division by zero")
    return F.scale(a, 1.0 / c)


def _max(a, b):  # max(a, b) = b + max(a − b, 0)
    return F.add(b, F.apply(F.RAMP, F.sub(a, b)))


def _min(a, b):  # min(a, b) = a − max(a − b, 0)
    return F.sub(a, F.apply(F.RAMP, F.sub(a, b)))


def _clamp(x, lo, hi):
    lo_v, hi_v = lo.const_value(), hi.const_value()
    if lo_v is not None and hi_v is not None and lo_v <= hi_v:
        return F.apply(F.clamp_outer(lo_v, hi_v), x)
    return _min(_max(x, lo), hi)


def _smoothstep(e0, e1, x):
    a, b = _const(e0), _const(e1)
    if a == b:
        raise pw.Unsupported("smoothstep with equal edges")
    t = F.apply(F.clamp_outer(0.0, 1.0), F.scale(F.add(x, F.constant(-a)), 1.0 / (b - a)))
    return F.mul(F.mul(t, t), F.add(F.constant(3.0), F.scale(t, -2.0)))


def _equal(d: F.Form) -> F.Form:
    """[d == 0] where d is piecewise constant; of anything else it would claim 0 almost
    everywhere, wrong for an atom that is discrete in disguise (float(k % 2) == 0.0)."""
    if not F.is_discrete(d):
        raise pw.Unsupported("== of a continuous value")
    return F.apply(F.IS_ZERO, d)


def _trunc(x: F.Form) -> F.Form:
    """trunc(x) = floor(x) + [x < 0]·[fract(x) > 0]: floor where x is integral or ≥ 0."""
    part = F.apply(F.FRACT, x)
    if part.const_value() == 0.0:  # integer-valued (int(floor(s)))
        return F.floor(x)
    correction = F.mul(F.apply(F.STEP_GT, F.scale(x, -1.0)), F.apply(F.STEP_GT, part))
    return F.add(F.floor(x), correction)


def _select(c, a, b):  # b + (a − b)·[c]
    return F.add(b, F.mul(F.sub(a, b), c))


# node kind (operator or builtin) -> rule on the forms of its arguments
RULES: dict[str, Callable[..., F.Form]] = {
    "add": F.add, "sub": F.sub, "neg": lambda a: F.scale(a, -1.0), "mul": F.mul, "div": _divide,
    "gt": lambda g, z: F.apply(F.STEP_GT, F.sub(g, z)),
    "ge": lambda g, z: F.apply(F.STEP_GE, F.sub(g, z)),
    "lt": lambda a, b: F.apply(F.STEP_GT, F.sub(b, a)),
    "le": lambda a, b: F.apply(F.STEP_GE, F.sub(b, a)),
    "eq": lambda a, b: _equal(F.sub(a, b)),
    "ne": lambda a, b: F.sub(F.constant(1.0), _equal(F.sub(a, b))),
    "and": F.mul, "or": lambda a, b: F.sub(F.add(a, b), F.mul(a, b)),
    "not": lambda a: F.sub(F.constant(1.0), a),
    "abs": lambda x: F.apply(F.ABS, x), "sign": lambda x: F.apply(F.SIGN, x),
    "fract": lambda x: F.apply(F.FRACT, x), "floor": F.floor,
    "ceil": lambda x: F.scale(F.floor(F.scale(x, -1.0)), -1.0), "trunc": _trunc,
    "round": lambda x: F.floor(F.add(x, F.constant(0.5))),  # but on the halfway points
    "mod": lambda x, c: F.mod(x, _const(c)) if _const(c) != 0.0 else _divide(x, c),
    "min": _min, "max": _max, "clamp": _clamp,
    "saturate": lambda x: F.apply(F.clamp_outer(0.0, 1.0), x),
    "smoothstep": _smoothstep,
    "mix": lambda a, b, t: F.add(a, F.mul(F.sub(b, a), t)),
    "select": _select,
}


@dataclass
class _Info:
    form: F.Form | None  # None: not a number the algebra handles (an opaque bool, an int...)
    derived: bool  # computed by a rule from its children's forms (constants too)
    atomized: tuple[int, ...] = ()  # children the rule took as atoms (see Forms._info)


def _unary_position(forms) -> int | None:
    """The one argument a rule is a univariate function of, the others constant (or None)."""
    live = [k for k, f in enumerate(forms) if f.const_value() is None]
    return live[0] if len(live) == 1 else None


def linear_part(f: F.Form) -> tuple[dict[int, float], float] | None:
    """(coefficient of each atom, constant) of a form linear in its atoms, else None."""
    vector: dict[int, float] = {}
    constant = 0.0
    for c, fs in f.terms:
        if not fs:
            constant += c
            continue
        if len(fs) > 1:
            return None
        atom, u = fs[0]
        if u.per is not None or u.aper.breaks or u.aper.degree > 1:
            return None
        p = u.aper.polys[0]  # in x itself (no breakpoints: origin 0)
        constant += c * p[0]
        vector[atom] = vector.get(atom, 0.0) + c * (p[1] if len(p) > 1 else 0.0)
    return {a: v for a, v in vector.items() if v != 0.0}, constant


def _direction(vector: dict[int, float]) -> tuple[tuple, float]:
    """(key of the line through ``vector``, its first coefficient): proportional linear
    combinations of the same atoms share the key."""
    first = vector[min(vector)]
    return tuple((a, pw._round(v / first)) for a, v in sorted(vector.items())), first


class Forms:
    """Forms of every node of a DAG, atoms numbered in a fixed order (structural keys).

    A node taken as an atom because its form is linear in several atoms (a sum of noises,
    1 − length(p)) is registered by its direction: a proportional combination of the same atoms
    elsewhere (−n, n − 1, the branch n of a hand-written clamp) is that atom's linear function,
    so a clamp, abs or max written out reaches the same function of one atom as the builtin."""

    def __init__(self, root: N.Expr):
        self.keys = Keys()
        self.atoms: dict[str, int] = {}
        self.atom_nodes: list[N.Expr] = []
        self.lines: dict[tuple, tuple[int, float, float]] = {}  # key -> (atom, slope, offset)
        self.trig: dict[int, tuple[int, float, float]] = {}  # atom = sin(a·x + b): (x, a, b)
        self.info: dict[int, _Info] = {}
        # what the pixel does not change (time, uniforms) is one value per frame: an atom,
        # never taken apart into pieces (a step of the time is no edge in the image)
        self.varies = depending(root, lambda e: isinstance(e, N.Input) and e.name in PER_PIXEL)
        for e in walk(root):
            self.info[id(e)] = self._info(e)

    def _on_line(self, f: F.Form) -> F.Form:
        """f as a linear function of a registered atom where its atoms lie on that atom's line."""
        lin = linear_part(f)
        if lin is None or len(lin[0]) < 2:
            return f
        key, first = _direction(lin[0])
        if key not in self.lines:
            return f
        atom, slope, offset = self.lines[key]  # atom = slope·U + offset on the unit line U
        k = first / slope  # f = first·U + c = k·(atom − offset) + c
        u = pw.Uni(pw.Pieces((), (pw.clean([0.0, k]),)))
        return F.make_form([(lin[1] - k * offset, ()), (1.0, ((atom, u),))])

    def _as_atom(self, node: N.Expr, f: F.Form) -> F.Form:
        """The argument ``node`` (form f) taken as an atom, registered by its line."""
        on_line = self._on_line(f)
        if on_line is not f:
            return on_line
        form = self._atom(node).form
        if form is None:  # (callers pass float nodes, which have one)
            raise TypeError(f"no atom form for a {node.ty} node")
        lin = linear_part(f)
        if lin is not None and len(lin[0]) >= 2:
            key, first = _direction(lin[0])
            self.lines[key] = (self.atoms[self.keys(node)], first, lin[1])
        return form

    def _atom(self, e: N.Expr) -> _Info:
        if e.ty != "float":
            return _Info(None, False)
        key = self.keys(e)
        if key not in self.atoms:
            self.atoms[key] = len(self.atom_nodes)
            self.atom_nodes.append(e)
        return _Info(F.make_form([(1.0, ((self.atoms[key], pw.VARIABLE),))]), False)

    def _trig_atom(self, e: N.Call) -> _Info:
        """sin or cos of a linear function of one atom: an atom, remembered with its phase
        (an argument of several atoms, such as s + t, is taken as one atom first)."""
        info = self._atom(e)
        arg = e.args[0]
        form = self.info[id(arg)].form
        lin = linear_part(form) if form is not None else None
        if (lin is None or len(lin[0]) != 1) and form is not None and self.info[id(arg)].derived:
            lin = linear_part(self._as_atom(arg, form))
        if lin is not None and len(lin[0]) == 1:
            (x, a), = lin[0].items()
            b = lin[1] + (math.pi / 2 if e.fn == "cos" else 0.0)  # cos θ = sin(θ + π/2)
            self.trig[self.atoms[self.keys(e)]] = (x, a, b)
        return info

    def _untrig(self, f: F.Form) -> F.Form:
        """Discrete functions of sin(a·x + b) as the periodic step functions of x they are."""
        if not self.trig or not any(a in self.trig and u.discrete and u.const_value() is None
                                    for _, fs in f.terms for a, u in fs):
            return f
        terms = []
        for c, fs in f.terms:
            factors: dict[int, pw.Uni] = {}
            for a, u in fs:
                if a in self.trig and u.discrete:
                    x, slope, phase = self.trig[a]
                    a, u = x, of_sine(u, slope, phase)
                factors[a] = pw.mul(factors[a], u) if a in factors else u
            terms.append((c, tuple(sorted(factors.items(), key=lambda t: t[0]))))
        return F.make_form(terms)

    def _info(self, e: N.Expr) -> _Info:
        out = self._rule_info(e)
        if out.derived and out.form is not None:
            try:
                out.form = self._untrig(out.form)
            except pw.Unsupported:
                return self._atom(e)
        return out

    def form(self, e: N.Expr) -> F.Form:
        """The form of a node known to have one (a derived node, a float atom)."""
        form = self.info[id(e)].form
        if form is None:
            raise TypeError(f"no form for a {type(e).__name__} node")
        return form

    def _rule_info(self, e: N.Expr) -> _Info:
        if id(e) not in self.varies and not isinstance(e, N.Const):
            return self._atom(e)
        if isinstance(e, N.Call) and e.fn in ("sin", "cos") and e.ty == "float":
            return self._trig_atom(e)
        if isinstance(e, N.Const):
            if e.ty in ("float", "bool"):
                return _Info(F.constant(float(e.value)), True)
            return _Info(None, False)
        kind = e.op if isinstance(e, N.Op) else e.fn if isinstance(e, N.Call) else (
            "select" if isinstance(e, N.Select) else None)
        if isinstance(e, N.Construct) and e.ty == "float" and e.args[0].ty == "bool":
            kind = "bool"
        rule = (lambda x: x) if kind == "bool" else RULES.get(kind) if kind is not None else None
        if rule is None or e.ty not in ("float", "bool"):
            return self._atom(e)
        if isinstance(e, N.Select):
            args: tuple[N.Expr, ...] = (e.cond, e.then, e.otherwise)
        elif isinstance(e, (N.Op, N.Call, N.Construct)):
            args = e.args
        else:  # (no rule: kind is None)
            raise TypeError(f"a rule for a {type(e).__name__} node")
        given = [self.info[id(a)].form for a in args]
        if any(f is None for f in given):
            return self._atom(e)
        forms = [self._on_line(f) for f in given if f is not None]  # (all are)
        try:
            return _Info(rule(*forms), True)
        except pw.Unsupported:
            pass
        # a univariate function of a form the algebra cannot take apart (several continuous
        # atoms: fract(s + t), saturate of a sum of noises): the argument itself is the atom,
        # so smoothstep(a, b, x) and its polynomial written out still reach one function
        k = _unary_position(forms) if kind not in ("select", "bool") else None
        if k is None or args[k].ty != "float" or not self.info[id(args[k])].derived:
            return self._atom(e)
        if isinstance(e, N.Op) and e.op in COMPARE and pulse(e):
            return self._atom(e)  # (fract(g) − d is no smooth atom: the pulse rule's, exact)
        forms[k] = self._as_atom(args[k], forms[k])
        try:
            return _Info(rule(*forms), True, (k,))
        except pw.Unsupported:
            return self._atom(e)


_LINEAR = {"add", "sub", "neg"}


def _nonlinear(e: N.Expr, info: Forms) -> bool:
    """Whether a derived node is a non-linear step of its region (not a sum or a scaling)."""
    if isinstance(e, N.Const) or (isinstance(e, N.Op) and e.op in _LINEAR):
        return False
    if isinstance(e, N.Op) and e.op in ("mul", "div"):
        return all(info.form(a).const_value() is None for a in e.args)
    # a select's blend then·s + else·(1 − s) is its comparison's own rule: one step for both
    return not isinstance(e, (N.Construct, N.Select))


def region(node: N.Expr, info: Forms) -> tuple[tuple[int, ...], int]:
    """(candidate sites, non-linear operations) inside a recognized node's derived region
    (not inside its atoms)."""
    sites, count, stack, seen = set(), 0, [node], set()
    used = set(info.form(node).atoms)
    while stack:
        e = stack.pop()
        if id(e) in seen:
            continue
        seen.add(id(e))
        i = info.info[id(e)]
        trig = info.atoms.get(info.keys(e)) if isinstance(e, N.Call) else None
        # a sine absorbed into a step function
        if isinstance(e, N.Call) and trig in info.trig and trig not in used:
            sites.update([e.site] if e.site is not None else [])
            count += 1
        elif i.derived:
            site = getattr(e, "site", None)
            if site is not None:
                sites.add(site)
            count += _nonlinear(e, info)
            stack.extend(c for k, c in enumerate(_operands(e)) if k not in i.atomized)
    return tuple(sorted(sites)), count


def of_sine(u: pw.Uni, a: float, b: float) -> pw.Uni:
    """u(sin(a·x + b)) for a piecewise constant u: periodic in x of period 2π/|a|, with
    breakpoints where sin(a·x + b) crosses u's (θ = asin β and π − asin β)."""
    period = 2.0 * math.pi / abs(a)
    cuts = {0.0}
    for beta in u.aper.breaks:
        if -1.0 < beta < 1.0:
            for theta in (math.asin(beta), math.pi - math.asin(beta)):
                cuts.add(((theta - b) / a) % period)
    edges = sorted(cuts) + [period]
    segs = [pw.Seg(lo, hi, lo, pw.clean([float(u(math.sin(a * (lo + hi) / 2 + b)))]))
            for lo, hi in zip(edges[:-1], edges[1:]) if hi > lo]
    return pw.normalize(pw.const_pieces(0.0), pw.from_segs(segs, pw._round(period)))


def covered_sites(node: N.Expr, info: Forms) -> tuple[int, ...]:
    return region(node, info)[0]


def _maximal(root: N.Expr, info: Forms) -> list[N.Expr]:
    """Derived, non-linear float nodes that are the output or feed a node the algebra does
    not absorb."""
    feeds_opaque = {id(root)}
    for e in walk(root):
        i = info.info[id(e)]
        for k, c in enumerate(_operands(e)):
            if not i.derived or k in i.atomized:
                feeds_opaque.add(id(c))
    out = []
    for e in walk(root):
        i = info.info[id(e)]
        if (e.ty == "float" and i.derived and i.form is not None and not i.form.trivial
                and id(e) in feeds_opaque):
            out.append(e)
    return out


def recognize(root: N.Expr, first_site: int) -> tuple[N.Expr, dict[int, tuple[int, ...]]]:
    """``root`` with its maximal piecewise subprograms wrapped; also new site → the source
    sites it covers (ids from ``first_site`` on, in source order of the covered sites; the
    copies of one subprogram made by loops and helper calls share one site)."""
    info = Forms(root)
    chosen = {}
    check = _Reproduction(root, info)
    for e in _maximal(root, info):
        covered, steps = region(e, info)
        # one non-linear step: that node's own rule already blurs exactly this function
        if covered and steps >= 2 and check(e):
            chosen[id(e)] = covered
    groups = sorted(set(chosen.values()), key=lambda c: (c[0], c))
    site_of = {c: first_site + k for k, c in enumerate(groups)}
    return _Wrap(info, chosen, site_of).run(root), {v: k for k, v in site_of.items()}


class _Wrap:
    """Rebuilds the DAG: a parent the algebra absorbs keeps a maximal child as it is (its own
    wrapper holds it), any other parent gets the child's Piecewise."""

    def __init__(self, info: Forms, chosen, site_of):
        self.info, self.chosen, self.site_of = info, chosen, site_of
        self.inner: dict[int, N.Expr] = {}
        self.outer: dict[int, N.Expr] = {}

    def run(self, root):
        for e in walk(root):
            i = self.info.info[id(e)]
            kids = [self.inner[id(c)] if i.derived and k not in i.atomized else self.outer[id(c)]
                    for k, c in enumerate(_operands(e))]
            rebuilt = with_children(e, kids)
            self.inner[id(e)] = rebuilt
            self.outer[id(e)] = self._wrap(e, rebuilt) if id(e) in self.chosen else rebuilt
        return self.outer[id(root)]

    def _wrap(self, e, body):
        form = self.info.info[id(e)].form
        assert form is not None  # a chosen node is one of _maximal's, which have a form
        used = form.atoms
        renumber = {a: k for k, a in enumerate(used)}
        local = F.Form(tuple((c, tuple((renumber[a], u) for a, u in fs)) for c, fs in form.terms))
        atoms = tuple(self._atom_node(self.info.atom_nodes[a]) for a in used)
        return N.Piecewise(body, atoms, local, "float", self.site_of[self.chosen[id(e)]])


    def _atom_node(self, node):
        """An atom as the body uses it: a derived node taken as an atom keeps its wrapper."""
        return (self.outer if self.info.info[id(node)].derived else self.inner)[id(node)]


def _operands(e: N.Expr) -> tuple:
    """A node's children in the order of its rule's arguments (a select: cond, then, else)."""
    return (e.cond, e.then, e.otherwise) if isinstance(e, N.Select) else e.children()


# ---- the band-limited form ----------------------------------------------------------------------

#: points a recognized subprogram's exact form is checked at, and the share that must agree
REPRODUCE_POINTS, REPRODUCE_SHARE = 256, 0.98
#: its blur against a Monte Carlo blur of the subprogram: points, samples a point, and how
#: much further (RMS, of values' range 1; MC's own error on a 0/1 pattern is about 0.04) than
#: the unfiltered subprogram it may be
MC_POINTS, MC_SAMPLES, MC_TOLERANCE = 64, 128, 0.05


#: below this magnitude (:func:`magnitude`) a form's float32 blur is not checked: its
#: rounding cannot cancel (the suite's forms are below 20)
SMALL_FORM = 64.0


def magnitude(form: F.Form) -> float:
    """The largest term of the form's polynomials over their pieces (each piece's Σ|c_j|L^j,
    L its length, 1 for the unbounded ones): how much float32 rounding its blur amplifies."""
    def pieces(p: pw.Pieces) -> float:
        out = 0.0
        for s in p.segs():
            length = max(abs(s.lo - s.origin), abs(s.hi - s.origin))
            length = length if math.isfinite(length) else 1.0
            out = max(out, sum(abs(c) * length ** j for j, c in enumerate(s.poly)))
        return out

    def uni(u: pw.Uni) -> float:
        return pieces(u.aper) + (pieces(u.per) if u.per is not None else 0.0)

    return max((abs(c) * math.prod(uni(u) for _, u in fs) for c, fs in form.terms),
               default=0.0)


class _Reproduction:
    """Whether a subprogram's exact form gives the values the shader computes in float32, at
    sample points of the scene (texture coordinates out to ±64, the other inputs at random),
    and whether its blur, printed as float32 IR, gives its float64 reference there at widths
    from 1e-4 to 1: the algebra is exact in real numbers, but a hash (webgl-noise's permute,
    mod 289 of a polynomial of a lattice coordinate) is a function of float32's rounding, and
    a form of large polynomials loses its blur to float32's cancellation; either "blur" is
    another function's (at 0.23 RMSE against the truth for every footprint, on such a
    noise), so the nodes stay to their own rules."""

    def __init__(self, root: N.Expr, info: Forms):
        import numpy as np

        self.np, self.info = np, info
        rng = np.random.default_rng(0)
        n = REPRODUCE_POINTS
        self.points = {name: rng.uniform(-64, 64, (n, 2)).astype(np.float32) if name == "uv"
                       else rng.uniform(-1, 1, (n,) if registry.size(name) == 1 else
                                        (n, registry.size(name))).astype(np.float32)
                       for name in registry.TYPES}
        self.points["time"] = np.full(n, 2.0, np.float32)
        # the Monte Carlo points: MC_POINTS texture coordinates, each moved MC_SAMPLES times
        rng = np.random.default_rng(2)
        m, k = MC_POINTS, MC_SAMPLES
        uv = rng.uniform(-16, 16, (m, 2)).astype(np.float32)
        self.sigma = np.repeat(10.0 ** rng.uniform(-3, np.log10(0.3), (m, 1)), 2, 1).astype(
            np.float32)
        self.base = {name: np.repeat(v[:1], m, 0) if name != "uv" else uv
                     for name, v in self.points.items()}
        self.moved = {name: np.repeat(v, k, 0) for name, v in self.base.items()}
        self.moved["uv"] = (np.repeat(uv, k, 0) + np.repeat(self.sigma, k, 0)
                            * rng.standard_normal((m * k, 2))).astype(np.float32)
        self.root = root
        self.sets = {"points": self.points, "base": self.base, "moved": self.moved}
        self.values: dict = {}  # point set -> id(node) -> values, the whole shader once
        self.widths: dict = {}  # id(atom) -> its dataflow width at the base points
        # one width model for every atom: their widths share nodes
        self.dataflow: Dataflow | None = None
        self.width_values: dict = {}  # id(width node) -> values at the base points
        self.cache: dict = {}

    def at(self, points: str, e: N.Expr):
        """e's values at one of the point sets, from one evaluation of the whole shader."""
        inputs = self.sets[points]
        if points not in self.values:
            self.values[points] = {id(v): out for v, out, _ in
                                   node_values(self.root, inputs, len(inputs["uv"]))}
        got = self.values[points].get(id(e))
        if got is None:  # (a node the shader no longer holds)
            got = evaluate_ir(e, inputs)
        return self.np.asarray(got, self.np.float64)

    def _agree(self, got, want) -> bool:
        """Within 1e-3 (relative above 1) at REPRODUCE_SHARE of the points where ``want`` is
        finite, or where it is not."""
        np = self.np
        ok = np.abs(got - want) <= 1e-3 * np.maximum(1.0, np.abs(want))
        return bool(np.mean(ok | ~np.isfinite(want)) >= REPRODUCE_SHARE)

    def __call__(self, e: N.Expr) -> bool:
        form = self.info.form(e)
        key = (form, self.info.keys(e))  # loops and helpers repeat one subprogram
        if key not in self.cache:
            self.cache[key] = self._check(e, form)
        return self.cache[key]

    def _check(self, e: N.Expr, form: F.Form) -> bool:
        np = self.np
        try:
            with np.errstate(all="ignore"):
                f32 = self.at("points", e)
                atoms = {a: self.at("points", self.info.atom_nodes[a]) for a in form.atoms}
                exact = np.broadcast_to(evaluate(form, atoms), f32.shape)
        except (ValueError, FloatingPointError):
            return False
        if not self._agree(exact, f32):
            return False
        holds = magnitude(form) <= SMALL_FORM or self._blur_holds(form, atoms)
        return holds and self.blurs_like_its_truth(e, form)

    def _blur_holds(self, form: F.Form, atoms: dict) -> bool:
        np = self.np
        rng = np.random.default_rng(1)
        n = REPRODUCE_POINTS
        names = {a: (f"a{a}", f"w{a}") for a in form.atoms}
        values = {}
        for a, (x, w) in names.items():
            finite = atoms[a][np.isfinite(atoms[a])]
            scale = max(float(np.std(finite)), 1e-3) if finite.size else 1.0
            values[x] = np.nan_to_num(atoms[a]).astype(np.float32)
            values[w] = (scale * 10.0 ** rng.uniform(-4, 0, n)).astype(np.float32)
        count = max(form.atoms) + 1
        inputs = [N.Input(names[a][0], "float") if a in names else B.ZERO for a in range(count)]
        widths = [N.Input(names[a][1], "float") if a in names else B.ZERO for a in range(count)]
        kernel = "tent"  # (its ramps' powers are the largest)
        with np.errstate(all="ignore"):
            got = np.asarray(evaluate_ir(emit(form, inputs, widths, kernel), values), np.float64)
            want = blur_reference(form, {a: values[x].astype(np.float64)
                                         for a, (x, _) in names.items()},
                                  {a: values[w].astype(np.float64)
                                   for a, (_, w) in names.items()}, kernel)
        return self._agree(got, np.broadcast_to(want, got.shape))

    def blurs_like_its_truth(self, e: N.Expr, form: F.Form) -> bool:
        """Whether the form's blur, with the atoms' dataflow widths, is no further from the
        subprogram's own Gaussian blur in the texture coordinate (Monte Carlo, MC_SAMPLES per
        point, at footprints from 1e-3 to 0.3) than the subprogram left unfiltered is: the
        blur is exact for independent atoms, and an atom the algebra cannot see into may
        depend on another (a lattice hash of floor(p) beside fract(p)), which the separable
        blur then treats as unrelated, at worse than one sample."""
        np = self.np
        at = self.base | {"sigma": self.sigma}
        with np.errstate(all="ignore"):
            values = {a: self.at("base", self.info.atom_nodes[a]) for a in form.atoms}
            widths = {}
            for a in form.atoms:
                node = self.info.atom_nodes[a]
                if id(node) not in self.widths:
                    self.dataflow = self.dataflow or Dataflow()
                    self.widths[id(node)] = np.abs(np.asarray(evaluate_ir(
                        self.dataflow.width(0, node), at, known=self.width_values),
                        np.float64))
                widths[a] = self.widths[id(node)]
            truth = self.at("moved", e).reshape(MC_POINTS, MC_SAMPLES, -1).mean(axis=1)
            truth = truth.reshape(self.at("base", e).shape)
            blur = blur_reference(form, values, widths, "gauss")
            point = self.at("base", e)
        keep = np.isfinite(truth)
        if not keep.any():
            return True
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # an all-NaN blur: not like it
            worse = np.sqrt(np.nanmean((np.broadcast_to(blur, truth.shape) - truth)[keep] ** 2))
            unfiltered = np.sqrt(np.nanmean(
                (np.broadcast_to(point, truth.shape) - truth)[keep] ** 2))
        return bool(worse <= unfiltered + MC_TOLERANCE)


def emit(form: F.Form, atoms, widths, kernel: str, gradients_of=None) -> N.Expr:
    """Σ coef · Π blur(U)(atom, w_atom): the exact blur of each factor (separable); with
    ``gradients_of`` (the shader's own atoms), plus the footprint's cross term in each product
    of two periodic factors (clbl.bandlimit.cross)."""
    ops = pwblur.IROps()
    cache: dict = {}

    def part(a, blur, p):
        """blur(p) of atom a, one per shape: p = k·q with q's largest coefficient 1, so the
        factors 0.5 + P and 0.5 − P of a checker's two products share P's blur."""
        k, q = pw.shape(p)
        key = (a, blur, q)
        if key not in cache:
            cache[key] = blur(q, atoms[a], widths[a], kernel, ops)
        return cache[key] if k == 1.0 else B.mul(B.f(k), cache[key])

    def factor(a, u):
        out = part(a, pwblur.blur_aperiodic, u.aper)
        return out if u.per is None else B.add(out, part(a, pwblur.blur_periodic, u.per))

    total = None
    for c, fs in form.terms:
        term = B.f(c)
        for a, u in fs:
            term = B.mul(term, factor(a, u))
        total = term if total is None else B.add(total, term)
    if total is None:
        return B.ZERO
    return total if gradients_of is None else cross.corrected(form, total, atoms, gradients_of,
                                                              factor)


def evaluate(form: F.Form, atom_values) -> "object":
    """The form's exact value (numpy float64) at the atoms' values (tests' reference)."""
    import numpy as np

    total = 0.0
    for c, fs in form.terms:
        term = np.float64(c)
        for a, u in fs:
            term = term * u(np.asarray(atom_values[a], np.float64))
        total = total + term
    return total


def blur_reference(form: F.Form, atom_values, widths, kernel: str):
    """The exact separable blur in float64 numpy (tests' reference for :func:`emit`)."""
    total = 0.0
    for c, fs in form.terms:
        term = c
        for a, u in fs:
            term = term * pwblur.blur(u, atom_values[a], widths[a], kernel)
        total = total + term
    return total

