"""The paper tables are well-formed data and the comparison logic can fail."""

import json

from driver.paperdata import PAPER_DIR, load_notes, load_table, resolve
from driver.report import BAD, MISSING, OK, compare, render_table


def test_every_paper_file_loads_with_sources():
    for path in sorted(PAPER_DIR.glob("*.json")):
        data = json.loads(path.read_text())
        assert data["paper"] and data["table"] and data["location"], path
        table = load_table(path, "x")
        assert table.cells, path


def test_table1_has_nine_rows_and_seven_columns():
    t = load_table(PAPER_DIR / "dv-table1.json", "table1")
    assert len(t.rows) == 9 and len(t.columns) == 8 and len(t.cells) == 72


def test_resolve_with_wildcards_and_defaults():
    data = {"a": {"1": {"g": {"2": 5}}, "2": {"g": {}}}}
    assert resolve(data, "a/*/g/2", default=0) == [5, 0]
    assert resolve(data, "a/1/g/2") == [5]
    assert resolve(data, "a/3/g/2") == []
    assert resolve({"t": [4, 5, 6]}, "t/1") == [5] and resolve({"t": [4]}, "t/3") == []


def test_compare_detects_mismatch_and_missing():
    t = load_table(PAPER_DIR / "dv-table1.json", "table1")
    row = {"n": 8, "N": 14, "dim_X": 7, "deg_X": 3, "dim_Xu": 8, "deg_Xu": 16, "degree_bound": 18}
    computed = {"table1": {"lambda+F+lambda": row, "lambda+E+lambda": dict(row, deg_Xu=51)}}
    verdicts = {v.cell.ident: v for v in compare(t, computed, {"cells": {}})}
    assert verdicts["Table 1/lambda+F+lambda/deg_Xu"].status == OK
    assert verdicts["Table 1/lambda+E+lambda/deg_Xu"].status == BAD
    assert verdicts["Table 1/F+lambda/deg_Xu"].status == MISSING
    md = render_table(t, list(verdicts.values()))
    assert "51 ✗ (paper 52)" in md


def test_every_note_points_to_a_finding():
    notes = load_notes("dv")
    assert set(notes["cells"].values()) <= set(notes["findings"])
    for f in notes["findings"].values():
        # an M2 session to rerun, or a driver command (numeric experiments)
        assert f["title"] and f["text"]
        assert "needsPackage" in f.get("session", "") or "python3 -m driver" in f.get("shell", "")


def test_terms_present_counts_printed_terms_up_to_global_sign():
    from driver.paperdata import terms_present
    ours = [[1, {"11": 2}], [-3, {"12": 1, "13": 1}]]
    assert terms_present([["-", {"11": 2}], ["+", {"12": 1, "13": 1}]], ours) == 2
    assert terms_present([["+", {"11": 2}], ["+", {"12": 1, "13": 1}]], ours) == 1
    assert terms_present([["+", {"22": 2}]], ours) == 0
