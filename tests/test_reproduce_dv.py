"""The DV sweep's random-section jobs (kind dv_section) and where their results land: every row
of Tables 1-3 gets deg X_[u] counted on random linear spaces, one job per seed; a seed that
disagrees is listed with the command that recomputes it."""

from __future__ import annotations

import json

import pytest

from driver.errors import DriverError
from driver.jobs import run_batch
from driver.paperdata import PAPER_DIR, load_notes, load_table
from driver.provenance import code_version
from driver.report import BAD, OK, compare, deviating_runs
from driver.papers.dv import (DV_SECTIONS, DV_SWEEP, TROPICAL_FANS, dv_jobs, dv_row_tables, recompute_dv,
                              write_tropical_fans)
from driver.reproduce import assemble, result_reader
from driver.store import Store


def test_section_jobs_per_profile():
    rows = dv_row_tables()
    assert len(rows) == 17 and rows["lambda+F+lambda"] == "table1" and rows["lambda1+E+lambda2"] == "table2"
    quick, full = dv_jobs("quick"), dv_jobs("full")
    assert quick[0]["kind"] == "dv" and full[0]["kind"] == "dv"
    q = [s for s in quick if s["kind"] == "dv_section"]
    assert len(q) == (17 - len(DV_SECTIONS["quick"]["skip"])) * 2 and {s["seed"] for s in q} == {1, 2}
    assert len([s for s in full if s["kind"] == "dv_section"]) == 17 * 10


def test_section_job_runs_and_rejects_bad_input():
    ok = run_batch([{"kind": "dv_section", "descriptor": "F+lambda", "seed": 2, "field": 32003}])[0]
    assert ok["status"] == "done" and ok["result"]["deg_Xu_section"] == 8, ok
    bad = run_batch([{"kind": "dv_section", "descriptor": "F+mu", "seed": 2, "field": 32003}])[0]
    assert bad["status"] == "failed" and "unknown descriptor F+mu" in bad["error"]
    with pytest.raises(DriverError, match="must be a prime, got 32004"):   # refused before M2 starts
        run_batch([{"kind": "dv_section", "descriptor": "F+lambda", "seed": 2, "field": 32004}])


def test_sections_are_assembled_and_a_deviating_seed_is_listed(tmp_path):
    specs = [{"kind": "dv", "seeds": [1, 2], "eliminate": True, "tables": ["table1"]}] + [
        {"kind": "dv_section", "descriptor": "F+lambda", "seed": s, "field": 32003} for s in (1, 2)]
    code = code_version("dv")
    with Store(tmp_path / "s.sqlite") as store:
        store.record("dv-quick", specs[0], "done", result={"table1": {"F+lambda": {"deg_Xu": 8}}}, code=code)
        store.record("dv-quick", specs[1], "done", result={"deg_Xu_section": 8, "ms": 1}, code=code)
        store.record("dv-quick", specs[2], "done", result={"deg_Xu_section": 9, "ms": 1}, code=code)
        computed, seeds = assemble(DV_SWEEP, specs, store)
    assert seeds == [1, 2]
    assert computed["table1"]["F+lambda"] == {"deg_Xu": 8, "deg_Xu_sections": {"1": 8, "2": 9}}
    table = load_table(PAPER_DIR / "dv-table1.json", "table1")
    verdicts = {v.cell.ident: v for v in compare(table, computed, load_notes("dv"))}
    assert verdicts["Table 1/F+lambda/deg_Xu"].status == OK
    assert verdicts["Table 1/F+lambda/deg_Xu_sections"].status == BAD
    lines = deviating_runs(list(verdicts.values()), recompute_dv(specs))
    assert len(lines) == 1 and "table1/F+lambda/deg_Xu_sections/2" in lines[0]
    assert '"descriptor":"F+lambda"' in lines[0] and '"seed":2' in lines[0]


def test_tropical_jobs_per_profile():
    from driver.papers.dv import DV_TROPICAL_DEGREES, DV_TROPICAL_MODELS
    quick, full = dv_jobs("quick"), dv_jobs("full")
    for jobs, prof in ((quick, "quick"), (full, "full")):
        assert [s["model"] for s in jobs if s["kind"] == "dv_tropical"] == DV_TROPICAL_MODELS == ["F", "E", "G", "G'"]
        assert [s["descriptor"] for s in jobs if s["kind"] == "dv_tropical_degree"] == DV_TROPICAL_DEGREES[prof]
        assert len([s for s in jobs if s["kind"] == "dv_theorem44"]) == 1
    assert "lambda1mu1+F+lambda2mu2" in DV_TROPICAL_DEGREES["full"]
    assert "lambda1mu1+F+lambda2mu2" not in DV_TROPICAL_DEGREES["quick"]
    assert "E+flambda" not in DV_TROPICAL_DEGREES["quick"] and "E+flambda" in DV_TROPICAL_DEGREES["full"]
    assert {"lambda+E+flambda", "lambda1+E+flambda2"} <= set(DV_TROPICAL_DEGREES["full"])


def test_tropical_fans_file(tmp_path):
    """The fans of the current code are written with the job that recomputes each; a model
    without a current result keeps its earlier entry (never dropped silently)."""
    specs = [{"kind": "dv_tropical", "model": m, "symmetry": True, "seed": 0} for m in ("F", "E")]
    fan = {"dim": 7, "lineality": 4, "f_vector": [1], "multiplicities": {"1": 1}, "rays": [[1]],
           "lineality_space": [], "maximal_cones": [[0]], "cone_multiplicities": [1], "symmetries": 72,
           "m2_version": "1.21", "gfan_version": "gfan0.6.2", "seconds": 1}
    path = tmp_path / TROPICAL_FANS
    path.write_text(json.dumps({"provenance": {}, "fans": {"E": {"old": True}}}))
    with Store(tmp_path / "s.sqlite") as store:
        store.record("dv-quick", specs[0], "done", result=fan, code=code_version("dv"))
        write_tropical_fans(path, specs, result_reader(store), {"command": "make reproduce-tables"})
    out = json.loads(path.read_text())
    assert out["provenance"] == {"command": "make reproduce-tables"} and out["fans"]["E"] == {"old": True}
    assert out["fans"]["F"]["maximal_cones"] == [[0]] and out["fans"]["F"]["code_version"] == code_version("dv")
    assert out["fans"]["F"]["recompute"] == \
        "python3 -m driver job '{\"kind\":\"dv_tropical\",\"model\":\"F\",\"seed\":0,\"symmetry\":true}'"


def test_tropical_jobs_run_and_land_in_table4(tmp_path):
    """Table 4's row F and the tropical degree of F+lambda computed by the jobs; a Table 4 row
    assembled from a stored result is compared cell by cell; a bad model is a clear failure."""
    specs = [{"kind": "dv", "seeds": [1], "eliminate": True, "tables": ["table4"]},
             {"kind": "dv_tropical", "model": "F", "symmetry": True, "seed": 0},
             {"kind": "dv_tropical_degree", "descriptor": "F+lambda", "seed": 0}]
    done = run_batch([specs[1]])[0]
    assert done["status"] == "done", done
    r = done["result"]
    assert (r["dim"], r["lineality"], r["f_vector"], r["multiplicities"]) == (7, 4, [9, 18, 15], {"1": 15})
    assert len(r["maximal_cones"]) == 15 and r["symmetries"] == 72 and r["gfan_version"].startswith("gfan")
    deg = run_batch([specs[2]])[0]
    assert deg["status"] == "done" and deg["result"]["deg_Xu_tropical"] == 8, deg
    bad = run_batch([{"kind": "dv_tropical", "model": "H", "symmetry": True, "seed": 0}])[0]
    assert bad["status"] == "failed" and "unknown model H" in bad["error"]
    code = code_version("dv")
    with Store(tmp_path / "s.sqlite") as store:
        store.record("dv-quick", specs[0], "done", result={}, code=code)
        store.record("dv-quick", specs[1], "done", result=r, code=code)
        # a G' row as the paper prints it for G (the exchange of finding DV-T4-swap)
        gp = {"kind": "dv_tropical", "model": "G'", "symmetry": True, "seed": 0}
        store.record("dv-quick", gp, "done", code=code, result={
            "dim": 6, "lineality": 1, "f_vector": [32, 213, 603, 780, 390], "multiplicities": {"1": 336, "2": 54}})
        store.record("dv-quick", specs[2], "done", result=deg["result"], code=code)
        computed, _ = assemble(DV_SWEEP, specs + [gp], store)
    assert "maximal_cones" not in computed["table4"]["F"] and computed["tropical_degrees"] == {"F+lambda": 8}
    table = load_table(PAPER_DIR / "dv-table4.json", "table4")
    verdicts = {v.cell.ident: v for v in compare(table, computed, load_notes("dv"))}
    for col in ("dim", "lineality", "f_vector", "multiplicities"):
        assert verdicts[f"Table 4/F/{col}"].status == OK
    assert verdicts["Table 4/G'/dim"].status == OK
    assert verdicts["Table 4/G'/f_vector"].status == BAD and verdicts["Table 4/G'/f_vector"].note == "DV-T4-swap"
    assert recompute_dv(specs + [gp])("table4/G'/f_vector") == \
        "python3 -m driver job '{\"kind\":\"dv_tropical\",\"model\":\"G'\",\"seed\":0,\"symmetry\":true}'"


def test_reports_of_a_selection_without_the_main_job(tmp_path):
    """--only may leave out the one "dv" job (every table row) or pick only it; the report then
    reads "not computed" where nothing was selected, never a KeyError."""
    from driver.reproduce import paper_jobs, report

    Store(tmp_path / "s.sqlite").close()
    for paper, part, only in [("dv", "algebra", ("kind=dv_tropical",)), ("dv", "algebra", ("kind=dv",)),
                              ("dv", "solver", ("seed=1",)), ("rm", None, ("kind=rm_section4",))]:
        assert paper_jobs(paper, "quick", only, part)
        out = tmp_path / "-".join((paper, str(part)) + only)
        summary = report(paper, "quick", out, "test", part=part, store_path=tmp_path / "s.sqlite", only=only,
                         log=lambda *_: None)
        assert summary and all(c["✓"] == 0 for c in summary.values())
        assert "--only" in (out / "README.md").read_text()
