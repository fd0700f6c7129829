"""The results store, job batches, sweeps through the local pool and through a real Dask
cluster on loopback, and what happens when jobs or the driver fail."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from driver.errors import DriverError
from driver.executors import make_executor
from driver.jobs import make_batches, run_batch, validate
from driver.store import SCHEMA_VERSION, Store, spec_hash
from driver.sweep import run_sweep

ROOT = Path(__file__).resolve().parent.parent


def probe(behaviour: str, seed: int = 0, **kw) -> dict:
    return {"kind": "probe", "behaviour": behaviour, "seed": seed, **kw}


# -- store ----------------------------------------------------------------------------------

def test_spec_hash_ignores_key_order():
    assert spec_hash({"a": 1, "b": [1, 2]}) == spec_hash({"b": [1, 2], "a": 1})
    assert spec_hash({"a": 1}) != spec_hash({"a": 2})


def test_store_records_once_and_keeps_done(tmp_path):
    with Store(tmp_path / "s.sqlite") as st:
        s = probe("ok", 1)
        st.record("sw", s, "failed", reason="error", error="boom")
        st.record("sw", s, "done", result={"x": 1})
        st.record("sw", s, "failed", reason="error")  # a done job is never overwritten
        rec = st.get(s)
        assert rec.status == "done" and rec.result == {"x": 1} and rec.attempts == 2
        assert st.done_hashes([spec_hash(s), "nope"]) == {spec_hash(s)}
        assert st.summary() == {"sw": {"done": 1}}
        with pytest.raises(DriverError, match="unknown job status"):
            st.record("sw", s, "maybe")
    # WAL mode
    assert sqlite3.connect(tmp_path / "s.sqlite").execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_store_reset_failed(tmp_path):
    with Store(tmp_path / "s.sqlite") as st:
        st.record("a", probe("ok", 1), "done", result=1)
        st.record("a", probe("ok", 2), "timeout", reason="timeout")
        st.record("b", probe("ok", 3), "failed", reason="error")
        assert st.reset_failed("a") == 1
        assert st.summary() == {"a": {"done": 1}, "b": {"failed": 1}}


def test_store_refuses_other_schema_and_foreign_files(tmp_path):
    p = tmp_path / "old.sqlite"
    Store(p).close()
    db = sqlite3.connect(p)
    db.execute("UPDATE meta SET value=? WHERE key='schema_version'", (str(SCHEMA_VERSION + 1),))
    db.commit()
    db.close()
    with pytest.raises(DriverError, match="schema version"):
        Store(p)
    q = tmp_path / "foreign.sqlite"
    db = sqlite3.connect(q)
    db.execute("CREATE TABLE t (x)")
    db.commit()
    db.close()
    with pytest.raises(DriverError, match="not a results store"):
        Store(q)
    r = tmp_path / "text.sqlite"
    r.write_text("hello, not a database" * 100)
    with pytest.raises(DriverError, match="not a results store"):
        Store(r)


# -- specs and batches ------------------------------------------------------------------------

def test_validate_rejects_malformed_specs():
    for bad, msg in [([1], "JSON object"), ({"kind": "x"}, "unknown kind"),
                     ({"kind": "rm", "n": 2, "seed": 1}, "needs field 'field'"),
                     ({"kind": "rm", "n": "2", "seed": 1, "field": 7}, "must be int"),
                     ({"kind": "rm", "n": True, "seed": 1, "field": 7}, "must be int"),
                     (probe("echo", text='"; error "injected"; "'), "quote")]:
        with pytest.raises(DriverError, match=msg):
            validate(bad)


def test_batches_group_by_everything_but_the_seed():
    specs = [{"kind": "rm", "n": 2, "seed": s, "field": 7} for s in range(5)] + \
            [{"kind": "rm", "n": 3, "seed": 1, "field": 7}]
    batches = make_batches(specs, 2)
    assert sorted(len(b) for b in batches) == [1, 1, 2, 2]
    assert all(len({b_["n"] for b_ in b}) == 1 for b in batches)


def test_string_fields_are_data_not_code():
    [o] = run_batch([probe("echo", text="1+1; exit 7; error boom")])
    assert o["status"] == "done" and o["result"] == {"text": "1+1; exit 7; error boom"}


@pytest.mark.parametrize("behaviour,status,reason", [
    ("error", "failed", "error"), ("crash", "failed", "error"), ("no-json", "failed", "no-json"),
    ("invalid-json", "failed", "invalid-json")])
def test_failures_become_failed_jobs_with_reasons(behaviour, status, reason):
    [o] = run_batch([probe(behaviour)])
    assert (o["status"], o["reason"]) == (status, reason)
    assert o["error"]


def test_timeout_and_memory_limit():
    [o] = run_batch([probe("sleep", value=30)], timeout=3)
    assert (o["status"], o["reason"]) == ("timeout", "timeout")
    [o] = run_batch([probe("memory", value=7)], memory_mb=1500)
    assert (o["status"], o["reason"]) == ("failed", "memory")


def test_a_spec_timeout_raises_the_limit_for_its_job():
    # the command line's 2 s would stop the 4 s sleep; the spec's own 60 s lets it finish
    [o] = run_batch([probe("sleep", value=4, timeout=60)], timeout=2)
    assert o["status"] == "done" and o["result"]["value"] == 4
    [o] = run_batch([probe("sleep", value=30, timeout=1)], timeout=3)
    assert (o["status"], o["reason"]) == ("timeout", "timeout")


@pytest.mark.parametrize("bad", [0, -5, "60", True, None])
def test_a_bad_spec_timeout_is_refused(bad):
    with pytest.raises(DriverError, match="field 'timeout' must be a positive, finite number"):
        validate(probe("ok", timeout=bad))


def test_a_failing_job_does_not_sink_its_batch():
    out = run_batch([probe("ok", 1, value=2), probe("error", 2), probe("ok", 3, value=5)])
    assert [o["status"] for o in out] == ["done", "failed", "done"]
    assert out[2]["result"]["square"] == 25


# -- sweeps -----------------------------------------------------------------------------------

def test_sweep_local_pool_records_everything_and_resumes(tmp_path):
    specs = [probe("ok", s, value=s) for s in range(6)] + [probe("error", 99), probe("no-json", 98)]
    with Store(tmp_path / "s.sqlite") as st, make_executor(None, 2) as ex:
        stats = run_sweep(st, "t", specs, ex, batch_size=3, progress=False)
        assert (stats.done, stats.failed, stats.skipped) == (6, 2, 0)
        assert st.get(probe("ok", 4, value=4)).result["square"] == 16
        assert {r.reason for r in st.records(status="failed")} == {"error", "no-json"}
        again = run_sweep(st, "t", specs, ex, batch_size=3, progress=False)
        assert (again.skipped, again.done, again.failed) == (6, 0, 2)


# the same spec and seed give the same result: tests/test_rm_package.py::test_same_seed_same_result
# (an rm job run twice), tests/test_minimal.py and tests/test_scenes.py (fel jobs)


KILL_SCRIPT = textwrap.dedent("""
    import sys
    sys.path.insert(0, {root!r})
    from driver.executors import make_executor
    from driver.store import Store
    from driver.sweep import run_sweep
    specs = [{{"kind": "probe", "behaviour": "sleep", "value": 1, "seed": s}} for s in range({n})]
    with Store({store!r}) as st, make_executor(None, 2) as ex:
        run_sweep(st, "k", specs, ex, batch_size=1, progress=False)
""")


def test_kill_minus_nine_then_rerun_loses_and_duplicates_nothing(tmp_path):
    store = tmp_path / "k.sqlite"
    n = 12
    script = tmp_path / "sweep.py"
    script.write_text(KILL_SCRIPT.format(root=str(ROOT), store=str(store), n=n))
    proc = subprocess.Popen([sys.executable, str(script)], start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline:  # wait until some, not all, jobs are in
        time.sleep(0.5)
        if store.exists():
            try:
                with Store(store) as st:
                    done = st.summary().get("k", {}).get("done", 0)
            except DriverError:
                continue
            if done >= 3:
                break
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    with Store(store) as st:
        before = {r.hash: r.result for r in st.records("k")}
    assert 3 <= len(before) < n
    proc = subprocess.run([sys.executable, str(script)], timeout=300)
    assert proc.returncode == 0
    with Store(store) as st:
        recs = list(st.records("k"))
        assert len(recs) == n and all(r.status == "done" for r in recs)
        assert all(r.attempts == 1 for r in recs)  # nothing recomputed or written twice
        assert all(r.result == before[r.hash] for r in recs if r.hash in before)
        rows = st._db.execute("SELECT COUNT(*), COUNT(DISTINCT hash) FROM jobs").fetchone()
        assert rows == (n, n)


# -- Dask ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def dask_cluster():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None, scheduler_port=0)
    yield cluster
    cluster.close()


def test_sweep_through_dask(tmp_path, dask_cluster):
    specs = [probe("ok", s, value=s) for s in range(5)] + [probe("error", 50)]
    with Store(tmp_path / "d.sqlite") as st, make_executor(dask_cluster.scheduler_address) as ex:
        stats = run_sweep(st, "d", specs, ex, batch_size=2, progress=False)
        assert (stats.done, stats.failed) == (5, 1)
        assert st.get(probe("ok", 3, value=3)).result["square"] == 9


def test_dask_worker_death_is_retried_or_recorded(tmp_path, dask_cluster):
    """A job that kills its Dask worker once is retried by Dask on another worker; one whose job
    process dies every time is recorded as crashed; the others are done."""
    marker = tmp_path / "died-once"
    once = probe("kill-parent", 1, marker=str(marker))
    always = probe("die", 2)
    with Store(tmp_path / "w.sqlite") as st, make_executor(dask_cluster.scheduler_address) as ex:
        stats = run_sweep(st, "w", [once, always, probe("ok", 3, value=1)], ex, batch_size=1, progress=False)
        assert marker.exists()
        assert st.get(once).status == "done"          # retried on a fresh worker
        rec = st.get(always)
        assert rec.status == "failed" and rec.reason == "crashed" and "status 17" in rec.error
        assert st.get(probe("ok", 3, value=1)).status == "done"
        assert stats.done + stats.failed == 3


def test_unreachable_scheduler_is_a_clear_error():
    with pytest.raises(DriverError, match="cannot reach the Dask scheduler"):
        with make_executor("tcp://127.0.0.1:1", connect_timeout=2):
            pass
