"""Every job kind's result has a schema (driver/schemas.py): the path of every cell of
tables/paper/*.json resolves in its sweep's assembled layout, the schemas are strict enough to
catch a renamed key, and results of the kinds that need no M2 validate (the M2 kinds are validated
wherever the tests run them: tests/m2helpers.py job_results)."""

from __future__ import annotations

import jsonschema
import pytest

from driver.jobs import KINDS
from driver.paperdata import PAPER_DIR, load_table
from driver.papers import paper_sweeps
from driver.schemas import COMPUTED_SCHEMAS, RESULT_SCHEMAS, schema_at, validate_result


def test_every_kind_has_a_schema_and_every_sweep_a_layout():
    assert set(RESULT_SCHEMAS) == set(KINDS)
    assert {sw.name for p in ("dv", "rm") for sw in paper_sweeps(p)} == set(COMPUTED_SCHEMAS)


@pytest.mark.parametrize("paper", ["dv", "rm"])
def test_every_paper_cell_path_is_in_its_sweeps_layout(paper):
    for sw in paper_sweeps(paper):
        for stem, prefix in sw.tables:
            cells = load_table(PAPER_DIR / f"{stem}.json", prefix).cells
            missing = [c.path for c in cells if schema_at(COMPUTED_SCHEMAS[sw.name], c.path) is None]
            assert cells and missing == [], (stem, missing)


def test_a_renamed_key_fails():
    row = {"seed": 1, "coordinates": "Original", "num_gens": 11, "ms_ideal": 5, "strategy": "TwoStage", "codim": 3,
           "by_total_degree": {"2": 2, "8": 9}, "num_classes": 2, "conjecture6": 11,
           "classes": {"string": "(1100):1", "counts": {"1100": 1}, "constant_on_orbits": True,
                       "orbit_totals": {"1100": 2}}}
    validate_result("rm", row)
    renamed = dict(row, numGens=row.pop("num_gens"))
    with pytest.raises(jsonschema.ValidationError, match="num_gens"):
        validate_result("rm", renamed)
    with pytest.raises(jsonschema.ValidationError):
        validate_result("rm", dict(row, num_gens="eleven"))
    assert schema_at(COMPUTED_SCHEMAS["rm"], "n2/1/numGens") is None
    assert schema_at(COMPUTED_SCHEMAS["rm"], "n2/1/classes/counts/1100") == {"type": "integer"}
    assert schema_at(COMPUTED_SCHEMAS["rm"], "n3/*/betti/totals/4") == {"type": "integer"}


def test_fel_and_class_results_validate():
    from driver.feljobs import aggregate, run_fel_job
    from driver.schemas import FEL_AGGREGATE
    res = run_fel_job({"kind": "fel", "scenario": "noise-free", "seed": 1, "count": 50})
    validate_result("fel", res)
    jsonschema.validate(aggregate([res]), FEL_AGGREGATE)
