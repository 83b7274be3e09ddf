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


def test_rows_carry_the_other_baseline_and_the_shades_cross_check():
    r = _result("checker", 0.05, 0.04, 9.0)
    r["rmse"]["16spp_random"] = 0.1
    r["baseline"] = "stratified"
    r["time_ratio"] |= {"16x1spp_over_bl": 7.5, "bl_over_1spp": 16 / 7.5}
    (row,) = rows({"checker": r})
    assert row["ratio_ours"] == pytest.approx(1.25) and row["ratio_other"] == pytest.approx(0.5)
    assert row["speedup_shades"] == 7.5 and row["bl_over_1spp"] == pytest.approx(16 / 7.5)
    assert "| 0.5 |" in markdown([row])
    (old,) = rows({"old": _result("checker", 0.05, 0.04, 9.0)})  # results from before both
    assert old["ratio_other"] is None and old["speedup_shades"] is None


def test_metrics_json_is_strict_json(tmp_path):
    """A PSNR of an exact match is infinite: json wrote Infinity, which is not JSON."""
    import json

    from clbl.report.outputs import write_json

    write_json(tmp_path / "m.json", {"psnr": {"bl": float("inf"), "1spp": 31.5},
                                     "x": [float("nan"), 1.0]})
    text = (tmp_path / "m.json").read_text()
    assert "Infinity" not in text and "NaN" not in text
    assert json.loads(text, parse_constant=lambda c: pytest.fail(c)) == {
        "psnr": {"bl": None, "1spp": 31.5}, "x": [None, 1.0]}


def test_sweep_summaries_keep_hostile_cells_inert(tmp_path):
    """A cell @SUM(1+1) ran as a formula in a spreadsheet; a | or <i> broke the Markdown table;
    a # ? or % in a folder's name broke image links."""
    import csv
    import io

    from clbl.report.html import img_link
    from clbl.report.suite import _md, csv_text

    table = [{"job": "@SUM(1+1)", "shader": "=cmd|' /C calc'!A0", "ratio_ours": -0.5,
              "kernel": "a | b <i>x</i>\nnext", "spp_baseline": 16}]
    cells = next(csv.DictReader(io.StringIO(csv_text(table))))
    assert cells["job"] == "'@SUM(1+1)" and cells["shader"].startswith("'=")
    assert cells["ratio_ours"] == "-0.5"  # numbers stay numbers
    row = _md(table[0]["kernel"])  # (each Markdown cell's text; markdown() joins them by |)
    assert "|" not in row.replace("\\|", "") and "<i>" not in row and "\n" not in row
    link = img_link(tmp_path / "run #1?%" / "truth.png", tmp_path, "truth")
    assert 'href="run%20%231%3F%25/truth.png"' in link
