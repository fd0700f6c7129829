"""DistortionVarieties through the driver: Tables 1-3 recomputed.

Tables 1 and 2 must reproduce every printed cell; Table 3 is checked against the
expected data in tests/expected/ (our computed values: the paper's rows for G and
G' are exchanged, see tables/notes/dv.json).
"""

import json
from pathlib import Path

import pytest

from driver.m2run import run_script
from driver.paperdata import PAPER_DIR, load_notes, load_table
from driver.report import OK, compare

EXPECTED = Path(__file__).parent / "expected"


@pytest.fixture(scope="module")
def computed(m2_available):
    return run_script("dv_tables.m2", {"seeds": [1], "eliminate": False,
                                       "tables": ["table1", "table2", "table3"]}, timeout=900)


@pytest.mark.parametrize("stem,prefix", [("dv-table1", "table1"), ("dv-table2", "table2")])
def test_tables_1_and_2_reproduce_every_cell(computed, stem, prefix):
    """Every cell, the degree on a random linear section (seed 1, dv_sections.m2) included."""
    table = load_table(PAPER_DIR / f"{stem}.json", prefix)
    rows = {desc: dict(row) for desc, row in computed[prefix].items()}
    for desc, row in rows.items():
        out = run_script("dv_sections.m2", {"descriptor": desc, "field": 32003, "seeds": [1]}, timeout=300)
        row["deg_Xu_sections"] = {"1": out["sections"]["1"]["deg_Xu_section"]}
    bad = [v.cell.ident for v in compare(table, {prefix: rows}, load_notes("dv")) if v.status != OK]
    assert bad == []


def test_theorem_32_agrees_with_the_ideal(computed):
    for t in ("table1", "table2", "table3"):
        for desc, row in computed[t].items():
            assert row["deg_Xu_theorem32"] == row["deg_Xu"], desc


def test_table3_regression(computed):
    expected = json.loads((EXPECTED / "dv-table3.json").read_text())
    for desc, exp in expected.items():
        row = computed["table3"][desc]
        assert {k: row[k] for k in exp} == exp, desc


def test_tables_1_and_2_ideals_regression(computed):
    # dimensions, degrees and generator degrees of X and X_[u] for every Table 1-2 row
    expected = json.loads((EXPECTED / "dv-tables12.json").read_text())["rows"]
    for key, exp in expected.items():
        t, desc = key.split("/", 1)
        row = computed[t][desc]
        assert {k: row[k] for k in exp} == exp, key
