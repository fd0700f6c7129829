"""Aggregation over seeds: a statement holds only if every run agrees; a deviating run is
reported with its seed and a command that recomputes it (synthetic store, no M2)."""

from driver import reproduce as rp
from driver.papers.rm import RM_SWEEP
from driver.provenance import code_version
from driver.store import Store, spec_hash


def test_deviating_seed_is_reported_with_its_command(tmp_path, monkeypatch):
    specs = [{"kind": "rm", "n": 2, "seed": s, "field": 32003} for s in (1, 2, 3)]
    monkeypatch.setattr(rp, "sweep_jobs", lambda sweep, profile, only=(): specs)
    store = tmp_path / "s.sqlite"
    with Store(store) as st:
        for s in specs:
            st.record("rm-quick", s, "done", m2_version="1.21", code=code_version("rm"),
                      result={"num_gens": 12 if s["seed"] == 2 else 11, "codim": 3, "conjecture6": 11})
    summary = rp.report("rm", "quick", tmp_path / "out", "test", store_path=store, log=lambda *a: None)
    page = (tmp_path / "out" / "rm-results.md").read_text()
    assert "| Prop1 | n = 2: minimal generators of J_A | 11 | 11 / 12 (differs across 3 seeds) | ✗ |" in page
    assert "## Runs that deviate" in page
    assert ("`RM results/Prop1/gens` at `n2/2/num_gens`: 12 (paper 11); recompute: "
            "`python3 -m driver job '{\"field\":32003,\"kind\":\"rm\",\"n\":2,\"seed\":2}'`") in page
    assert "n2/1/" not in page.split("## Runs that deviate")[1].split("##")[0]
    assert summary["rm-results"]["✗"] >= 1


def test_failed_jobs_are_listed_and_read_not_computed(tmp_path, monkeypatch):
    specs = [{"kind": "rm", "n": 2, "seed": 1, "field": 32003}]
    monkeypatch.setattr(rp, "sweep_jobs", lambda sweep, profile, only=(): specs)
    store = tmp_path / "s.sqlite"
    with Store(store) as st:
        st.record("rm-quick", specs[0], "timeout", reason="timeout", error="slow")
    rp.report("rm", "quick", tmp_path / "out", "test", store_path=store, log=lambda *a: None)
    page = (tmp_path / "out" / "rm-results.md").read_text()
    assert "| Prop1 | n = 2: minimal generators of J_A | 11 | not computed | — |" in page
    readme = (tmp_path / "out" / "README.md").read_text()
    assert "timeout (timeout)" in readme


def test_results_of_other_code_do_not_count(tmp_path, monkeypatch):
    specs = [{"kind": "rm", "n": 2, "seed": 1, "field": 32003}]
    monkeypatch.setattr(rp, "sweep_jobs", lambda sweep, profile, only=(): specs)
    store = tmp_path / "s.sqlite"
    with Store(store) as st:
        st.record("rm-quick", specs[0], "done", result={"num_gens": 11, "conjecture6": 11}, code="older")
        assert st.done_hashes([spec_hash(specs[0])], code_version("rm")) == set()
        # the rerun replaces it
        st.record("rm-quick", specs[0], "done", result={"num_gens": 11, "conjecture6": 11}, code=code_version("rm"))
        assert st.get(specs[0]).code == code_version("rm")
    rp.report("rm", "quick", tmp_path / "out", "test", store_path=store, log=lambda *a: None)
    assert "| 11 | 11 | ✓ |" in (tmp_path / "out" / "rm-results.md").read_text()


def test_a_change_of_one_papers_code_leaves_the_others_results_current(tmp_path, monkeypatch):
    """Results are recorded with the code version of their kind's group (provenance.CODE_GROUPS):
    a change of the solver's files (group "fel") leaves an rm result current, a change of the
    rm files does not; a result recorded with the hash of all files (earlier drivers) does not count."""
    import shutil

    from driver import provenance as pv
    from driver.jobs import kinds
    from driver.sweep import run_sweep

    # every job kind has a group, and the groups cover every file of CODE_FILES except the bench
    # scripts and the templates' generators (which compute no stored result)
    assert {pv.code_group(k) for k in kinds()} == set(pv.CODE_GROUPS)  # the test kind "probe" too
    root = pv.REPO_ROOT
    files = lambda pats: {p for pat in pats for p in root.glob(pat)}  # noqa: E731
    grouped = set().union(*(files(g) for g in pv.CODE_GROUPS.values()))
    assert grouped <= files(pv.CODE_FILES)
    assert {p.relative_to(root).as_posix() for p in files(pv.CODE_FILES) - grouped} == \
        {"driver/m2/dv_bench.m2", "driver/m2/rm_bench.m2", "driver/m2/solver_template.m2",
         "driver/m2/problem_template.m2"}
    import pytest
    with pytest.raises(ValueError, match="belongs to no code group"):
        pv.code_group("xyz_job")

    # a copy of the code files in a temporary root: change one group's file and look
    fake = tmp_path / "repo"
    for p in files(pv.CODE_FILES):
        q = fake / p.relative_to(root)
        q.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(p, q)
    monkeypatch.setattr(pv, "REPO_ROOT", fake)
    rm_spec = {"kind": "rm", "n": 2, "seed": 1, "field": 32003}
    monkeypatch.setattr(rp, "sweep_jobs", lambda sweep, profile, only=(): [rm_spec])
    store = tmp_path / "s.sqlite"
    with Store(store) as st:
        st.record("rm-quick", rm_spec, "done", result={"num_gens": 11, "conjecture6": 11},
                  code=pv.code_version("rm"))
        before_all = pv.code_version()
        (fake / "driver" / "minimal.py").write_text("# the solver changed\n")
        assert pv.code_version() != before_all and pv.code_version("rm") in pv.current_codes()["rm"]
        assert st.done_hashes([spec_hash(rm_spec)], pv.current_codes()["rm"]) == {spec_hash(rm_spec)}
        computed, _ = rp.assemble(RM_SWEEP, [rm_spec], st)
        assert computed["n2"]["1"]["num_gens"] == 11
        # a sweep skips it
        stats = run_sweep(st, "rm-quick", [rm_spec], executor=None, progress=False)
        assert (stats.total, stats.skipped) == (1, 1)
        # an rm file changed: the result is stale
        (fake / "RigidMultiview.m2").write_text("-- changed\n")
        computed, _ = rp.assemble(RM_SWEEP, [rm_spec], st)
        assert "n2" not in computed
        # the hash of all files (what drivers before the code groups recorded) does not count
        st.record("rm-quick", rm_spec, "done", result={"num_gens": 11, "conjecture6": 11}, code=pv.code_version())
        assert rp.assemble(RM_SWEEP, [rm_spec], st)[0] == {} or "n2" not in rp.assemble(RM_SWEEP, [rm_spec], st)[0]


def test_seed_ranges():
    from driver.profiles import seed_ranges
    assert seed_ranges([3, 1, 2, 5, 7, 8]) == "1-3, 5, 7-8"
    assert seed_ranges(list(range(1, 501))) == "1-500"
    assert seed_ranges([4]) == "4" and seed_ranges(None) == "None"
