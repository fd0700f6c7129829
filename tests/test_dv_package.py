"""DistortionVarieties through the driver: Tables 1-3 recomputed.

Tables 1 and 2 must reproduce every printed cell; Table 3 is checked against the
expected data in tests/expected/ (our computed values: the paper's rows for G and
G' are exchanged, see tables/notes/dv.json).
"""

import json
from pathlib import Path

import pytest

from m2helpers import job_results
from driver.paperdata import PAPER_DIR, load_notes, load_table
from driver.report import OK, compare

EXPECTED = Path(__file__).parent / "expected"


@pytest.fixture(scope="module")
def computed(m2_available):
    [out] = job_results([{"kind": "dv", "seeds": [1], "eliminate": False, "tables": ["table1", "table2", "table3"]}])
    return out


@pytest.mark.parametrize("stem,prefix", [("dv-table1", "table1"), ("dv-table2", "table2")])
def test_tables_1_and_2_reproduce_every_cell(computed, stem, prefix):
    """Every cell, the degree on a random linear section (kind dv_section, seed 1) included."""
    table = load_table(PAPER_DIR / f"{stem}.json", prefix)
    rows = {desc: dict(row) for desc, row in computed[prefix].items()}
    specs = [{"kind": "dv_section", "descriptor": desc, "seed": 1, "field": 32003} for desc in rows]
    for spec, out in zip(specs, job_results(specs, timeout=300 * len(specs))):
        rows[spec["descriptor"]]["deg_Xu_sections"] = {"1": out["deg_Xu_section"]}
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


def test_examples_and_tropical_jobs_have_their_schemas(m2_available):
    """The kinds not run above, each validated by job_results against driver/schemas.py."""
    [ex] = job_results([{"kind": "dv", "seeds": [1], "eliminate": False, "tables": ["examples"]}])
    assert ex["examples"]["2.1"]["scroll_deg"] == 6 and ex["examples"]["4.1"]["deg_Xu"] == 10
    fan, deg, thm = job_results([{"kind": "dv_tropical", "model": "F", "symmetry": True, "seed": 0}])[0], \
        job_results([{"kind": "dv_tropical_degree", "descriptor": "F+lambda", "seed": 0}])[0], \
        job_results([{"kind": "dv_theorem44", "seed": 0}])[0]
    assert fan["f_vector"] == [9, 18, 15] and deg["deg_Xu_tropical"] == 8
    assert all(e["agree"] for e in thm["examples"].values())
