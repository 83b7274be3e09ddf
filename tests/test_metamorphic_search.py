"""The metamorphic corpus after the quick search: each idiom's spellings searched, fitted and
scored within TOLERANCE of the best spelling (the Generality issue).  The searches are the
suite's longest tests, so they have this file to themselves: ``make test`` runs a file per
worker, and this one then runs beside the rest instead of after it."""

from __future__ import annotations

import pytest

from test_metamorphic import SETTINGS, _assert_agree, agreement_cases
from clbl.testing import metamorphic as M


@pytest.mark.slow
@pytest.mark.metamorphic
@pytest.mark.parametrize("idiom", agreement_cases("search"))
def test_spellings_search_alike(idiom):
    """The quick search at SETTINGS.search_size: within TOLERANCE of the best spelling (the
    unfiltered renders are tests/test_metamorphic.py's)."""
    result = M.measure_idiom(idiom, SETTINGS, search=True, unfiltered=False)
    _assert_agree(result, "search")
    # and no spelling's result is further from the truth than one sample of it
    worse = {(s.name, views): errors for s in result.spellings
             for views, errors in s.searched.items() if errors[0] > errors[1]}
    assert not worse, f"{idiom}: searched results worse than 1 spp (bl, 1spp): {worse}"
