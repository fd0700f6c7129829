"""Aggregation over seeds: a statement holds only if every run agrees; a deviating run is
reported with its seed and a command that recomputes it (synthetic store, no M2)."""

from driver import reproduce as rp
from driver.provenance import code_version
from driver.store import Store, spec_hash


def test_deviating_seed_is_reported_with_its_command(tmp_path, monkeypatch):
    specs = [{"kind": "rm", "n": 2, "seed": s, "field": 32003} for s in (1, 2, 3)]
    monkeypatch.setattr(rp, "paper_jobs", lambda paper, profile: specs)
    store = tmp_path / "s.sqlite"
    with Store(store) as st:
        for s in specs:
            st.record("rm-quick", s, "done", m2_version="1.21", code=code_version(),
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
    monkeypatch.setattr(rp, "paper_jobs", lambda paper, profile: specs)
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
    monkeypatch.setattr(rp, "paper_jobs", lambda paper, profile: specs)
    store = tmp_path / "s.sqlite"
    with Store(store) as st:
        st.record("rm-quick", specs[0], "done", result={"num_gens": 11, "conjecture6": 11}, code="older")
        assert st.done_hashes([spec_hash(specs[0])], code_version()) == set()
        # the rerun replaces it
        st.record("rm-quick", specs[0], "done", result={"num_gens": 11, "conjecture6": 11}, code=code_version())
        assert st.get(specs[0]).code == code_version()
    rp.report("rm", "quick", tmp_path / "out", "test", store_path=store, log=lambda *a: None)
    assert "| 11 | 11 | ✓ |" in (tmp_path / "out" / "rm-results.md").read_text()
