"""The suite table beside the paper's Table 2: order, ratios and the goal counts."""

from __future__ import annotations

import pytest

from clbl.report.suite import goals, markdown, rows


def _result(name, bl, ss16, speed, seed=0):
    return {"name": name, "kernel": "tent", "seed": seed, "chosen": [0],
            "rmse": {"1spp": 0.5, "16spp": ss16, "bl": bl},
            "rmse_heldout": {"16spp": ss16, "bl": bl},
            "time_ratio": {"ss16_over_bl": speed}, "search": {"wall_s": 1.0}}


def test_rows_follow_table_2_and_count_the_goals():
    results = {"zz": _result("mine", 0.1, 0.1, 20.0), "perlin": _result("perlin", 0.02, 0.01, 5.0),
               "step": _result("step", 0.001, 0.003, 16.0), "checker": _result("checker", 0.05,
                                                                               0.05, 9.0)}
    table = rows(results)
    assert [r["job"] for r in table] == ["step", "checker", "perlin", "zz"]  # Table 2, then others
    assert table[1]["ratio_ours"] == pytest.approx(1.0)
    assert table[1]["ratio_paper"] == pytest.approx(0.58) and table[3]["ratio_paper"] is None
    assert table[0]["ratio_paper"] is None  # the paper gives step no ratio
    text = goals(table)
    assert text.startswith("3 of 4 at or below the 16-spp error")
    assert "3 of 4 at least 8x faster" in text
    assert "the paper: 1 of 2 with a ratio" in text  # checker 0.58, perlin 2.15
    assert text in markdown(table)
