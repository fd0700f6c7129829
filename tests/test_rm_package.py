"""RigidMultiview through the driver: n = 2 invariants for several seeds."""

import json
from pathlib import Path

import pytest

from driver.errors import DriverError
from m2helpers import job_results

EXPECTED = json.loads((Path(__file__).parent / "expected" / "rm-n2.json").read_text())


@pytest.fixture(scope="module")
def computed(m2_available):
    specs = [{"kind": "rm", "n": 2, "seed": s, "field": 32003} for s in (1, 2, 3)]
    return {"n2": {str(s["seed"]): r for s, r in zip(specs, job_results(specs))}}


@pytest.mark.parametrize("seed", ["1", "2", "3"])
def test_n2_betti_table_regression(computed, seed):
    row = computed["n2"][seed]
    assert row["num_gens"] == EXPECTED["num_gens"]
    assert row["betti"]["totals"] == EXPECTED["betti_totals"]
    assert row["betti"]["rows"] == EXPECTED["betti_rows"]
    assert row["betti"]["multigraded"] == EXPECTED["betti_multigraded"]  # the full Z^4-graded table
    assert row["multidegree"] == EXPECTED["multidegree"]
    assert row["last_syzygy_degrees"] == EXPECTED["last_syzygy_degrees"]
    assert row["codim"] == EXPECTED["codim"] and row["cohen_macaulay"] is False
    assert row["corollary2"] and row["sparse_equals_eliminate"] and row["remark5_gb_is_minimal"]


def test_same_seed_same_result(m2_available):
    spec = {"kind": "rm", "n": 2, "seed": 7, "field": 32003}
    [a] = job_results([spec], timeout=600)
    [b] = job_results([spec], timeout=600)
    a.pop("ms_ideal"), b.pop("ms_ideal")
    assert a == b


def test_n3_over_QQ_and_ZZp_agree(m2_available):
    # Proposition 3 over QQ and over ZZ/32003 for the same integer cameras (reduced mod p):
    # the same generator degrees, which the reproduction over ZZ/p relies on
    spec = {"kind": "rm", "n": 3, "seed": 1, "options": {"integer_cameras": True}}
    [qq] = job_results([dict(spec, field=0)])
    [zp] = job_results([dict(spec, field=32003)])
    assert qq["num_gens"] == zp["num_gens"] == 177
    assert qq["classes"]["counts"] == zp["classes"]["counts"]
    assert qq["by_total_degree"] == zp["by_total_degree"]


def test_n3_betti_table_regression(m2_available):
    # Table 1: the whole Betti table of S/J_A for n = 3 (about a minute), against our stored values
    expected = json.loads((Path(__file__).parent / "expected" / "rm-n3-betti.json").read_text())
    [row] = job_results([{"kind": "rm", "n": 3, "seed": 1, "field": 32003, "options": {"betti3": True}}],
                        timeout=1200)
    assert row["num_gens"] == 177
    assert row["betti"]["totals"] == expected["totals"]
    assert row["betti"]["rows"] == expected["rows"]


def test_n3_job_by_strategy_triples(m2_available):
    # the strategy of the full profile's n = 5 jobs, on n = 3: the certified ideal, its codimension
    # from the certificate's basis (codim J_A = 4n - 5), and the checks that were made
    from driver.jobs import run_batch
    [o] = run_batch([{"kind": "rm", "n": 3, "seed": 1, "field": 32003, "options": {"strategy": "Triples"}}],
                    timeout=600)
    row = o["result"]
    assert o["status"] == "done" and row["strategy"] == "Triples"
    assert row["num_gens"] == 177 and row["codim"] == 7
    assert row["certificate"] and all(row["certificate"].values()) and len(row["certificate"]) == 3
    with pytest.raises(DriverError, match="unknown strategy 'Fast' for kind 'rm'"):
        run_batch([{"kind": "rm", "n": 3, "seed": 1, "field": 32003, "options": {"strategy": "Fast"}}])


def test_section4_job_has_its_schema(m2_available):
    [s4] = job_results([{"kind": "rm_section4", "seed": 1, "field": 32003, "parts": ["example14", "corollary13"]}])
    assert s4["example14"]["sym2_gens"] == 7 and s4["corollary13"]["111"]["dim"] == 6
