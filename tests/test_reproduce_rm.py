"""The RM sweep's specs and where their results land (driver/reproduce.py): the interpolation
jobs of Example 14 and the class jobs of Table 2 / Conjecture 6 next to the elimination jobs,
as the paper cells expect."""

from __future__ import annotations

from driver.rigidsamples import support_orbits
from driver.provenance import code_version
from driver.papers.rm import RM_SWEEP, recompute_rm, rm_jobs
from driver.reproduce import assemble
from driver.store import Store


def test_quick_rm_specs_include_the_interpolation_jobs():
    specs = rm_jobs("quick")
    interp = [s for s in specs if s["kind"] == "rm_interp"]
    assert {(s["model"], s["n"]) for s in interp} == {("unlabeled", 2), ("rigid", 2)}  # n = 3: full only
    assert all(s["max_total"] == 8 for s in interp if s["model"] == "rigid")
    classes = [s for s in specs if s["kind"] == "rm_class"]
    # every class of multidegrees involving all k cameras, k = 2..7, total degree 2..8, seed 1
    assert len(classes) == sum(len(support_orbits(k, t)) for k in range(2, 8) for t in range(2, 9))
    assert {s["seed"] for s in classes} == {1} and all(len(s["degree"]) == 2 * s["n"] for s in classes)
    assert all(s["field"] == 32003 for s in interp + classes)
    full = rm_jobs("full")
    assert any(s["kind"] == "rm_interp" and s["model"] == "rigid" and s["n"] == 3 for s in full)
    full_classes = [s for s in full if s["kind"] == "rm_class"]
    assert {s["seed"] for s in full_classes} == {1, 2, 3}
    assert all(sum(s["degree"]) <= 8 for s in full_classes)
    # degree 9: one rm_classes job per number of cameras, the largest first (the longest job)
    assert [(s["n"], s["total"]) for s in full if s["kind"] == "rm_classes"] == [(6, 9), (5, 9), (4, 9), (3, 9), (2, 9)]
    assert sum(1 for s in full if s["kind"] == "rm_interp" and s["model"] == "unlabeled") == 50
    # n = 5 only in the full profile, by Strategy "Triples" with a wall-clock limit of its own
    assert not any(s["kind"] == "rm" and s["n"] == 5 for s in specs)
    n5 = [s for s in full if s["kind"] == "rm" and s["n"] == 5]
    assert [s["seed"] for s in n5] == [1, 2, 3]
    assert all(s["options"] == {"strategy": "Triples"} and s["timeout"] >= 3 * 3600 for s in n5)
    assert all("strategy" not in s.get("options", {}) for s in full if s["kind"] == "rm" and s["n"] < 5)
    # Proposition 12 runs for the extra Example 14 seeds too
    assert any(s["kind"] == "rm_section4" and s["seed"] == 2 and "proposition12" in s["parts"] for s in specs)


def _class_result(spec, count):
    from driver.rigidsamples import orbit_size
    d = spec["degree"]
    return {"n": spec["n"], "degree": "".join(map(str, d)), "total": sum(d), "orbit": orbit_size(d),
            "count": count, "interp_seconds": 0.5}


def test_assemble_places_results_for_the_paper_cells(tmp_path):
    specs = [{"kind": "rm_section4", "seed": 1, "field": 32003, "parts": ["example14"]},
             {"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": 1, "field": 32003, "max_total": 6}]
    # the n = 2 classes of total degree 2 and 8 that carry generators, the rest with none
    pair = [{"kind": "rm_class", "n": 2, "seed": 1, "field": 32003, "degree": list(rep)}
            for t in range(2, 9) for rep, _ in support_orbits(2, t)]
    triple = [{"kind": "rm_class", "n": 3, "seed": 1, "field": 32003, "degree": list(rep)}
              for t in range(2, 9) for rep, _ in support_orbits(3, t)]
    counts = {"1100": 1, "2222": 9}
    code = code_version("rm")
    with Store(tmp_path / "s.sqlite") as store:
        store.record("rm-quick", specs[0], "done", result={"example14": {"sym2_gens": 7}}, code=code)
        store.record("rm-quick", specs[1], "done", result={"new_gens": 9}, code=code)
        for s in pair:
            key = "".join(map(str, s["degree"]))
            store.record("rm-quick", s, "done", result=_class_result(s, counts.get(key, 0)), code=code)
        # the three-camera classes: one of another code version, so no n = 3 row
        for i, s in enumerate(triple):
            store.record("rm-quick", s, "done", result=_class_result(s, 0), code=code if i else "other")
        computed, _ = assemble(RM_SWEEP, specs + pair + triple, store)
    assert computed["section4"]["1"]["example14"] == {"sym2_gens": 7}
    assert computed["section4"]["1"]["example14_interp"] == {"new_gens": 9}
    row = computed["interp"]["n2"]["1"]
    # (1,1,0,0) has orbit 2 (swapping u and v), (2,2,2,2) orbit 1: Proposition 1's 2 + 9
    assert row["by_total_degree"] == {"2": 2, "8": 9} and row["num_gens"] == 11 and row["involving_all"] == 11
    assert "n3" not in computed["interp"]
    command_for = recompute_rm(specs + pair)
    assert '"model":"table2"' in command_for("interp/n2/1/num_gens")
    assert '"model":"unlabeled"' in command_for("section4/1/example14_interp/new_gens")
    assert '"rm_section4"' in command_for("section4/1/example14/sym2_gens")


def test_conjecture6_section_validates_classes_against_elimination():
    """The interpolation rows are listed, and the count of every class involving all n cameras
    (zero when not listed) is compared with the eliminated ideal's count for the paper's class
    containing it (cameras permuted independently on the u and v sides)."""
    from driver.papers.rm import conjecture6_interp_lines, paper_class
    assert paper_class((2, 2, 0, 2, 0, 2)) == (2, 2, 0, 2, 2, 0) and paper_class((0, 0, 1, 1)) == (1, 1, 0, 0) and paper_class((0, 1, 1, 0)) == (1, 0, 1, 0)
    row = {"by_total_degree": {"2": 2, "8": 9}, "num_gens": 11, "max_cameras_involved": 2, "involving_all": 11,
           "jobs": 110, "interp_seconds": 3.0, "skipped": [], "totals": [2, 8],
           "classes": [{"cameras": 2, "class": "1100", "count": 1, "orbit": 2},
                       {"cameras": 2, "class": "2222", "count": 9, "orbit": 1}]}
    agree = {"n2": {"1": {"classes": {"constant_on_orbits": True, "counts": {"1100": 1, "2222": 9}}}},
             "interp": {"n2": {"1": row}}}
    text = "\n".join(conjecture6_interp_lines(agree))
    assert "| 2 | 1 | 2: 2, 8: 9 | 11 | 2 | 11 | 110 | 3.0 |" in text
    assert "| 2 | 1 | 42 (2 with generators) | ✓ |" in text
    differ = {"n2": {"1": {"classes": {"constant_on_orbits": True, "counts": {"1100": 1, "2222": 8}}}},
              "interp": {"n2": {"1": row}}}
    assert "✗ (ours, elimination): {'2222': (9, 8)}" in "\n".join(conjecture6_interp_lines(differ))


def test_a_row_with_skipped_pieces_gives_only_lower_bounds():
    """A class over the memory cap must not let its row pass for a complete count."""
    from driver.interpjobs import table2_row
    classes = [{"n": 2, "total": 2, "degree": "1100", "orbit": 2, "count": 1},
               {"n": 2, "total": 8, "degree": "2222", "orbit": 1,
                "skipped": {"degree": "2222", "rows": 1316, "columns": 1296}}]
    row = table2_row(2, classes, [2, 8])
    assert "num_gens" not in row and "by_total_degree" not in row
    assert row["num_gens_lower_bound"] == 2 and len(row["skipped"]) == 1


def test_degree9_rows_come_from_grouped_jobs(tmp_path):
    """The full profile's degree-9 jobs (rm_classes, one per number of cameras) are assembled
    into the n{k}_degree9 rows only when every job of k <= n cameras is done, with the number
    of classes the check settled, and the n = 5 row's recompute command is the five-camera job."""
    from driver.interpjobs import grouped_class_specs
    from driver.papers.rm import conjecture6_interp_lines
    jobs = grouped_class_specs(5, 1, 32003, [9])
    code = code_version("rm")

    def result(spec):
        rows = [dict(_class_result({"n": spec["n"], "degree": list(rep)}, 0), certified=True)
                for rep, _ in support_orbits(spec["n"], 9)]
        return {"n": spec["n"], "total": 9, "classes": rows, "interp_seconds": 1.0}
    with Store(tmp_path / "s.sqlite") as store:
        for s in jobs:
            if s["n"] != 4:
                store.record("rm-full", s, "done", result=result(s), code=code)
        partial, _ = assemble(RM_SWEEP, jobs, store)
        assert set(partial["interp"]) == {"n2_degree9", "n3_degree9"}
        store.record("rm-full", jobs[1], "done", result=result(jobs[1]), code=code)
        computed, _ = assemble(RM_SWEEP, jobs, store)
    row = computed["interp"]["n5_degree9"]["1"]
    assert row["num_gens"] == 0 and row["jobs"] == 4
    assert row["certified"] == sum(len(support_orbits(k, 9)) for k in range(2, 6))
    assert '"rm_classes"' in recompute_rm(jobs)("interp/n5_degree9/1/num_gens")
    text = "\n".join(conjecture6_interp_lines(computed))
    assert "Total degree 9, n = 5, seed 1: 0 minimal generators (4 jobs" in text and "settled" in text


def test_validation_per_multidegree():
    """Every multidegree of total degree <= 8 (n = 2): the interpolation's count against the
    elimination's count for the paper class containing it; a difference is shown."""
    from driver.papers.rm import multidegree_validation_lines
    elim = {"classes": {"constant_on_orbits": True, "counts": {"1100": 1, "2222": 9}}}
    res = {"degrees": {"1100": 1, "0011": 1, "2222": 9}, "max_total": 8, "skipped": [], "interp_seconds": 2.0}
    text = "\n".join(multidegree_validation_lines({"n2": {"1": elim}, "interp": {"multidegrees_n2": {"1": res}}}))
    assert "| 2 | 1 | 494 (total degree <= 8) | 3 | ✓ | 2.0 |" in text
    wrong = dict(res, degrees={"1100": 1, "2222": 9})
    text = "\n".join(multidegree_validation_lines({"n2": {"1": elim}, "interp": {"multidegrees_n2": {"1": wrong}}}))
    assert "✗ 1 differ (ours, elimination): {'0011': (0, 1)}" in text
    assert "not comparable" in "\n".join(multidegree_validation_lines({"interp": {"multidegrees_n2": {"1": res}}}))


def test_rm_strategies_match_the_package():
    # the driver's list of strategies (checked before M2 starts) is the package's own
    import re
    from pathlib import Path

    from driver.jobs import RM_STRATEGIES
    src = (Path(__file__).resolve().parent.parent / "RigidMultiview" / "rigid.m2").read_text()
    m2_list = re.search(r"^rigidStrategies = \{(.*)\}$", src, re.M).group(1)
    assert tuple(re.findall(r'"([^"]+)"', m2_list)) == RM_STRATEGIES


def test_only_runs_and_reports_a_selection_of_the_full_profile(tmp_path):
    """--only kind=rm --only n=5: the full profile's three n = 5 eliminations alone; the report of
    the selection places their results in Table 2's n = 5 row, the other rows read "not computed",
    and its README names the selection.  Results here are synthetic (the counts of a computed run
    are asserted by the committed tables, not by this test)."""
    import pytest
    from driver.errors import DriverError
    from driver.reproduce import paper_jobs, report
    from driver.selection import selection_slug

    n5 = paper_jobs("rm", "full", ("kind=rm", "n=5"))
    assert [(s["n"], s["seed"], s["options"]["strategy"]) for s in n5] == [(5, 1, "Triples"), (5, 2, "Triples"),
                                                                             (5, 3, "Triples")]
    assert paper_jobs("rm", "full", ("kind=rm", "n=5", "seed=2,3")) == n5[1:]
    assert selection_slug(("n=5", "kind=rm")) == "kind-rm_n-5"
    for bad, msg in [(("nn=5",), "no job of rm-full has the field"), (("n5",), "expected FIELD=VALUE"),
                     (("n=",), "expected FIELD=VALUE"), (("kind=rm", "n=9"), "selects none of the")]:
        with pytest.raises(DriverError, match=msg):
            paper_jobs("rm", "full", bad)
    by_degree = {"2": 20, "3": 20, "6": 100, "7": 1200, "8": 3600}
    code = code_version("rm")
    with Store(tmp_path / "s.sqlite") as store:
        for s in n5[:2]:
            store.record("rm-full", s, "done", code=code,
                         result={"by_total_degree": by_degree, "num_gens": 4940, "conjecture6": 4940})
        store.record("rm-full", n5[2], "timeout", reason="timeout")
        store.record("rm-full", {"kind": "rm", "n": 4, "seed": 7, "field": 32003}, "failed", reason="error")
    out = tmp_path / "out"
    summary = report("rm", "full", out, "test", store_path=tmp_path / "s.sqlite", only=("kind=rm", "n=5"),
                     log=lambda *_: None)
    page = (out / "rm-table2.md").read_text()
    n5_row = next(line for line in page.splitlines() if line.startswith("| n = 5 (`n5`)"))
    assert "4940 (2 seeds) ✓" in n5_row and "3600 (2 seeds) ✓" in n5_row
    assert "| n = 4 (`n4`) | not computed" in page
    assert summary["rm-table2"]["✓"] == 6
    readme = (out / "README.md").read_text()
    assert "full (--only kind=rm n=5)" in readme
    # only the selection's failed job is listed, not the n = 4 one outside it
    assert '"n":5' in readme and '"seed":3' in readme and '"n":4' not in readme
    # the report of the whole profile links the selection's folder
    report("rm", "full", tmp_path, "test", store_path=tmp_path / "s.sqlite", log=lambda *_: None)
    assert "- [out](out/README.md)" in (tmp_path / "README.md").read_text()


def test_retry_with_only_resets_the_selected_failed_jobs(tmp_path):
    from driver.store import spec_hash
    a, b = ({"kind": "rm", "n": 5, "seed": s, "field": 32003} for s in (1, 2))
    with Store(tmp_path / "s.sqlite") as store:
        store.record("rm-full", a, "failed", reason="error")
        store.record("rm-full", b, "timeout", reason="timeout")
        assert store.reset_failed("rm-full", [spec_hash(b)]) == 1
        assert store.get(a).status == "failed" and store.get(b) is None
