"""The device library: every function a generated shader calls, written once as IR
(clbl.library.dsl) and printed by each target (clbl.codegen.functions).

Importing the package registers the functions: the shared helpers and erfc
(clbl.library.common), the band-limited primitives (clbl.library.primitives) and noise
(clbl.library.noise).
"""

from clbl.library import common, noise, primitives  # noqa: F401  (registration)
from clbl.library.registry import FUNCTIONS, INTRINSICS, closure, resolve

__all__ = ["FUNCTIONS", "INTRINSICS", "closure", "resolve"]
