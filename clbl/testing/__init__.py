"""Test-support code shipped with the package, like ``numpy.testing``.

Pieces that clbl's own tests and benchmarks share, kept importable (and free of
test-runner dependencies) so that a suite or script outside the repository can use
them too:

* :mod:`clbl.testing.fuzz` -- seeded fuzz inputs for the shader front end (corpus,
  token vocabularies, mutations, random programs) and the check that a
  :class:`~clbl.lang.ShaderError` is properly located.
"""
