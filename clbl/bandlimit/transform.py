"""The whole-shader transform: replace a chosen set of candidate nodes by their
band-limited versions (method.md section 4).

- Replaced builtin calls and squares go through the rule table with the width
  of their argument from a width model, measured on the original shader.
- A select whose condition is a replaced comparison becomes a step-merged
  blend ``then·s + otherwise·(1 − s)`` with s the band-limited step.
- Linear combinations stay linear and separable products are products of
  band-limited factors: nothing to do, since each factor's own nodes are
  replaced with their own widths.  Loops were unrolled by elaboration.

The result keeps the original inputs plus ``sigma`` (σ_s, σ_t) and, for the
linear width model, ``params``.
"""

from __future__ import annotations

from dataclasses import dataclass

from clbl.bandlimit.rules import RULES, Options, prim
from clbl.bandlimit.widths import Linear, width_model
from clbl.ir import build as B
from clbl.ir import nodes as N
from clbl.ir.mapper import IdentityMapper, walk

COMPARISONS = {"lt", "le", "gt", "ge"}


def candidates(root: N.Expr) -> dict[int, str]:
    """Replaceable sites in ``root``: site → builtin name ('sq' squares, 'cmp' comparisons)."""
    found = {}
    for e in walk(root):
        site = getattr(e, "site", None)
        if site is None:
            continue
        if isinstance(e, N.Call) and e.fn in RULES:
            found[site] = e.fn
        elif isinstance(e, N.Op) and e.op == "mul":
            found[site] = "sq"
        elif isinstance(e, N.Op) and e.op in COMPARISONS:
            found[site] = "cmp"
    return dict(sorted(found.items()))


class BandLimit(IdentityMapper):
    def __init__(self, replace: set[int], widths, options: Options):
        super().__init__()
        self.replace, self.widths, self.options = replace, widths, options
        self.steps: dict[int, N.Expr] = {}  # one band-limited step per replaced condition

    def map_Call(self, e):
        args = self._tuple(e.args)
        if e.site not in self.replace or e.fn not in RULES:
            return self._rebuild(e, args=args)
        rule = RULES[e.fn]
        w = self.widths.width(e.site, rule.argument(e.args))
        return rule.apply(args, w, self.options)

    def map_Op(self, e):
        args = self._tuple(e.args)
        if e.site in self.replace and e.op == "mul":
            w = self.widths.width(e.site, e.args[0])
            return RULES["sq"].apply(args, w, self.options)
        return self._rebuild(e, args=args)

    def map_Select(self, e):
        c = e.cond
        if not (isinstance(c, N.Op) and c.op in COMPARISONS and c.site in self.replace):
            return super().map_Select(e)
        s = self.steps.get(id(c))
        if s is None:
            a, b = c.args
            g = B.sub(a, b) if c.op in ("gt", "ge") else B.sub(b, a)  # true where g >= 0
            w = self.widths.width(c.site, g)
            ta, tb = self(a), self(b)
            s = prim("step0", B.sub(ta, tb) if c.op in ("gt", "ge") else B.sub(tb, ta), w,
                     self.options)
            self.steps[id(c)] = s
        then, other = self(e.then), self(e.otherwise)
        return B.add(B.mul(then, s), B.mul(other, B.sub(B.ONE, s)))


@dataclass(frozen=True)
class Transformed:
    root: N.Expr
    replaced: tuple[int, ...]
    param_count: int  # number of ``params`` the linear width model reads


def bandlimit(root: N.Expr, replace="all", kernel: str = "gauss",
              widths: str = "dataflow") -> Transformed:
    """Band-limit ``root``: ``replace`` is 'all', 'none' or an iterable of site ids."""
    sites = candidates(root)
    if replace == "all":
        chosen = set(sites)
    elif replace == "none":
        chosen = set()
    else:
        chosen = set(replace)
        unknown = chosen - set(sites)
        if unknown:
            raise ValueError(f"no candidate node(s) {sorted(unknown)}; candidates: "
                             + ", ".join(f"{i} ({n})" for i, n in sites.items()))
    model = width_model(widths)
    out = BandLimit(chosen, model, Options(kernel))(root)
    count = model.count if isinstance(model, Linear) else 0
    return Transformed(out, tuple(sorted(chosen)), count)
