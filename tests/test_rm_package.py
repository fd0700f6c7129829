"""RigidMultiview through the driver: n = 2 invariants for several seeds, error messages."""

import json
from pathlib import Path

import pytest
from m2helpers import first_error_line, m2_errors

from driver.m2run import run_script

EXPECTED = json.loads((Path(__file__).parent / "expected" / "rm-n2.json").read_text())


@pytest.fixture(scope="module")
def computed(m2_available):
    return run_script("rm_tables.m2", {"field": 32003, "seeds": {"2": [1, 2, 3]}}, timeout=900)


@pytest.mark.parametrize("seed", ["1", "2", "3"])
def test_n2_betti_table_regression(computed, seed):
    row = computed["n2"][seed]
    assert row["num_gens"] == EXPECTED["num_gens"]
    assert row["betti"]["totals"] == EXPECTED["betti_totals"]
    assert row["betti"]["rows"] == EXPECTED["betti_rows"]
    assert row["last_syzygy_degrees"] == EXPECTED["last_syzygy_degrees"]
    assert row["codim"] == EXPECTED["codim"] and row["cohen_macaulay"] is False
    assert row["corollary2"] and row["sparse_equals_eliminate"] and row["remark5_gb_is_minimal"]


def test_same_seed_same_result(m2_available):
    spec = {"field": 32003, "seeds": {"2": [7]}}
    a = run_script("rm_tables.m2", spec, timeout=600)["n2"]["7"]
    b = run_script("rm_tables.m2", spec, timeout=600)["n2"]["7"]
    a.pop("ms_ideal"), b.pop("ms_ideal")
    assert a == b


BAD_INPUT = [
    ("randomCameras 1", "expected n >= 2"),
    ("rigidMultiviewIdeal {A#0}", "at least n = 2 cameras"),
    ("rigidMultiviewIdeal {A#0, matrix{{1,2,3},{4,5,6},{7,8,9}}}", "expected a 3x4 matrix"),
    ("rigidMultiviewIdeal {A#0, matrix{{1,0,0,0},{1,0,0,0},{0,0,1,0}}}", "has rank 2"),
    ("rigidMultiviewIdeal {A#0, A#0}", "coincide"),
    ("f = focalPoints A; rigidMultiviewIdeal {A#0, A#1, transpose gens ker transpose(f#0 + f#1)}", "collinear"),
    ("rigidMultiviewIdeal {A#0, sub(A#1, ZZ/101)}", "different rings"),
    ('rigidMultiviewIdeal(A, Strategy => "Magic")', "unknown Strategy"),
    ("rigidMultiviewIdeal(A, Constraint => a_0 + b_0)", "not bihomogeneous"),
    ("rigidMultiviewIdeal(A, Constraint => (a_0*b_0) * (a_1*b_1))", "reducible"),
    ("rigidMultiviewIdeal(A, Constraint => a_0*b_0 + a_1)", "not bihomogeneous"),
    ("rigidMultiviewIdeal(A, Constraint => a_0 + a_1)", "both X and Y"),
    ("sixteenOctics A", "needs n >= 3"),
    ("epipole(A, 1, 1)", "two distinct camera indices"),
]


@pytest.fixture(scope="module")
def error_outputs(m2_available):
    return m2_errors("RigidMultiview", "A = randomCameras(2, Seed => 1); T = QQ[a_0..a_3, b_0..b_3]", [c for c, _ in BAD_INPUT])


@pytest.mark.parametrize("code,message", BAD_INPUT)
def test_bad_input_gives_a_clear_error(error_outputs, code, message):
    rc, out = error_outputs[code]
    assert rc != 0
    first = first_error_line(out)
    assert message in first, first
