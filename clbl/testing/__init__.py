"""Test-support code shipped with the package, like ``numpy.testing``.

Pieces that clbl's own tests and benchmarks share, kept importable (and free of
test-runner dependencies) so that a suite or script outside the repository can use
them too:

* :mod:`clbl.testing.fuzz` -- seeded fuzz inputs for the shader front end (corpus,
  token vocabularies, mutations, token streams) and the check that a
  :class:`~clbl.lang.ShaderError` is properly located;
* :mod:`clbl.testing.programs` -- random programs shaped like the grammar, for the type
  checker and the elaborator;
* :mod:`clbl.testing.tools` -- the system tools tests need, failing (never skipping) when one
  is missing.
"""
