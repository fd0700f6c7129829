"""The RM sweep's specs and where their results land (driver/reproduce.py): the interpolation
jobs of Example 14 and Table 2 next to the elimination jobs, as the paper cells expect."""

from __future__ import annotations

from driver.provenance import code_version
from driver.reproduce import assemble, recompute_command, rm_jobs
from driver.store import Store


def test_quick_rm_specs_include_the_interpolation_jobs():
    specs = rm_jobs("quick")
    interp = [s for s in specs if s["kind"] == "rm_interp"]
    assert {(s["model"], s["n"]) for s in interp} == {("unlabeled", 2), ("table2", 3)}
    assert all(s["field"] == 32003 for s in interp)
    full = rm_jobs("full")
    assert {s["n"] for s in full if s["kind"] == "rm_interp" and s["model"] == "table2"} == {3, 4, 5}
    assert sum(1 for s in full if s["kind"] == "rm_interp" and s["model"] == "unlabeled") == 50
    # Proposition 12 runs for the extra Example 14 seeds too
    assert any(s["kind"] == "rm_section4" and s["seed"] == 2 and "proposition12" in s["parts"] for s in specs)


def test_assemble_places_results_for_the_paper_cells(tmp_path):
    specs = [{"kind": "rm_section4", "seed": 1, "field": 32003, "parts": ["example14"]},
             {"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": 1, "field": 32003, "max_total": 6},
             {"kind": "rm_interp", "model": "table2", "n": 3, "seed": 1, "field": 32003, "max_total": 8}]
    code = code_version()
    with Store(tmp_path / "s.sqlite") as store:
        store.record("rm-quick", specs[0], "done", result={"example14": {"sym2_gens": 7}}, code=code)
        store.record("rm-quick", specs[1], "done", result={"new_gens": 9}, code=code)
        store.record("rm-quick", specs[2], "done", result={"num_gens": 177}, code=code)
        # a result of other code does not count
        stale = dict(specs[2], seed=2)
        store.record("rm-quick", stale, "done", result={"num_gens": 0}, code="other")
        computed, _ = assemble("rm", specs + [stale], store)
    assert computed["section4"]["1"]["example14"] == {"sym2_gens": 7}
    assert computed["section4"]["1"]["example14_interp"] == {"new_gens": 9}
    assert computed["interp"]["n3"] == {"1": {"num_gens": 177}}
    command_for = recompute_command("rm", specs)
    assert '"model":"table2"' in command_for("interp/n3/1/num_gens")
    assert '"model":"unlabeled"' in command_for("section4/1/example14_interp/new_gens")
    assert '"rm_section4"' in command_for("section4/1/example14/sym2_gens")
