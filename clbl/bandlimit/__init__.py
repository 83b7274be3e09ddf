"""Band-limiting: the primitive library (f̂ = f convolved with a variance-matched kernel of
standard deviation w, for the Gaussian, box and tent kernels), the rule table that maps each
builtin to its band-limited form, the width models and the AST transform.

:mod:`clbl.bandlimit.primitives` holds the numpy references and the registry of the primitives,
whose device functions clbl/library writes once for every target.
"""
