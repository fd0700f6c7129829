"""DistortionVarieties through the driver: Tables 1-3 recomputed, error messages.

Tables 1 and 2 must reproduce every printed cell; Table 3 is checked against the
expected data in tests/expected/ (our computed values: the paper's rows for G and
G' are exchanged, see tables/notes/dv.json).
"""

import json
from pathlib import Path

import pytest
from m2helpers import first_error_line, m2_errors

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
    table = load_table(PAPER_DIR / f"{stem}.json", prefix)
    bad = [v.cell.ident for v in compare(table, computed, load_notes("dv")) if v.status != OK]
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


BAD_INPUT = [
    ('distortionIdeal(ideal(x*y-z^2), {1,2})', "has 3 variables"),
    ('distortionIdeal(ideal(x*y-z^2), {1,-2,0})', "negative entry -2"),
    ('distortionIdeal(ideal(x*y-z^2), {1,1/2,0})', "is not an integer"),
    ('distortionIdeal(ideal(x*y-z^2), {0,0,0})', "nonzero distortion vector"),
    ('distortionIdeal(ideal(x*y-z^2), {})', "nonempty"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0}}, {}, {{1}}})', "u_1 is empty"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0}}, {{0,1}}, {{1}}})', "mixed length"),
    ('distortionIdeal(ideal(x*y-z), {0,1,1})', "not homogeneous"),
    ('distortionIdeal(ideal(x*y-z^2), {0,1,1}, Strategy => "Magic")', "unknown Strategy"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0,0},{0,1}}, {{0,0},{1,0}}, {{2,2},{1,1}}}, Strategy => "Iterated")',
     "not a succession of one-parameter distortions"),
    ('distortionIdeal(ideal(x*y-z^2), {{{0,0},{0,1}}, {{0,0},{1,0}}, {{2,2},{1,1}}}, Strategy => "Groebner")',
     "needs a one-parameter vector"),
    ('distortionDegree(ideal(x*y-z), {0,1,1})', "not homogeneous"),
    ('degreeBound(ideal(x*y-z^2), {1,2,3,4})', "has 3 variables"),
    ('twoViewModel "H"', "unknown model or descriptor"),
    ('distortionConfiguration "lambda+H+lambda"', "unknown model or descriptor"),
    ('distortionConfiguration "f+F+lambda"', "F is already uncalibrated"),
    ('distortionConfiguration "F"', "no distortion parameter"),
    ('distortionConfiguration "lambda+F+kappa"', "cannot read"),
    ('scrollIdeal {{{0,0}}, {{0,0},{1,0}}}', "use cayleyIdeal"),
    ('distort(x^2, 0, {1,2,3,4})', "has 3 variables"),
    ('distort(x^2+y^2, 5, {1,2,3})', "does not exist"),
    ('distort(x^2, 0, {1,2,3}, ScrollOrder => "Up")', "unknown ScrollOrder"),
    ('chowPoint ideal(x+y)', "not a monomial"),
]


@pytest.fixture(scope="module")
def error_outputs(m2_available):
    return m2_errors("DistortionVarieties", "R = QQ[x,y,z]", [c for c, _ in BAD_INPUT])


@pytest.mark.parametrize("code,message", BAD_INPUT)
def test_bad_input_gives_a_clear_error(error_outputs, code, message):
    rc, out = error_outputs[code]
    assert rc != 0
    first = first_error_line(out)
    # the message names the function and the problem, not an M2 internal
    assert message in first, first
    assert code.split("(")[0].split(" ")[0] in first, first
