"""RigidMultiview through the driver: n = 2 invariants for several seeds."""

import json
from pathlib import Path

import pytest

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
