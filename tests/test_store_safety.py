"""The store under concurrency and damage: one transaction per result, two sweeps sharing one
store, stale claims, and empty, damaged and read-only files refused with a clear message."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from driver.cli import main
from driver.errors import DriverError
from driver.executors import make_executor
from driver.store import Store, spec_hash
from driver.sweep import run_sweep

ROOT = Path(__file__).resolve().parent.parent

WRITER = textwrap.dedent("""
    import sys
    from driver.store import Store
    spec = {"kind": "probe", "behaviour": "ok", "seed": 1}
    with Store(sys.argv[1]) as st:
        for i in range(300):
            st.record("w", spec, sys.argv[2], result={"i": i} if sys.argv[2] == "done" else None,
                      reason=None if sys.argv[2] == "done" else "error", code="c1")
""")


def test_a_done_result_is_never_replaced_by_a_concurrent_failure(tmp_path):
    store = tmp_path / "w.sqlite"
    Store(store).close()
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([sys.executable, str(script), str(store), status], env=env)
             for status in ("failed", "done", "failed")]
    assert [p.wait(timeout=120) for p in procs] == [0, 0, 0]
    with Store(store) as st:
        rec = st.get({"kind": "probe", "behaviour": "ok", "seed": 1})
    assert rec.status == "done" and rec.result == {"i": 0}   # the first done stays, whatever came after


SWEEP = textwrap.dedent("""
    import sys
    from driver.executors import make_executor
    from driver.store import Store
    from driver.sweep import run_sweep
    specs = [{{"kind": "probe_py", "behaviour": "sleep", "value": 0.5, "seed": s, "log": {log!r}}} for s in range(16)]
    with Store({store!r}) as st, make_executor(None, 2) as ex:
        stats = run_sweep(st, "s", specs, ex, batch_size=1, progress=False, window=2)
    print(stats.done, stats.elsewhere, stats.skipped)
""")


def test_two_sweeps_on_one_store_share_the_work(tmp_path):
    log, store = tmp_path / "runs.log", tmp_path / "s.sqlite"
    script = tmp_path / "sweep.py"
    script.write_text(SWEEP.format(log=str(log), store=str(store)))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([sys.executable, str(script)], env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=300)[0].split() for p in procs]
    assert [p.returncode for p in procs] == [0, 0]
    runs = log.read_text().split()
    assert sorted(runs, key=int) == [str(s) for s in range(16)]        # each job ran once
    done = [int(o[0]) for o in outs]
    assert sum(done) == 16 and min(done) > 0                          # both worked
    assert all(int(o[0]) + int(o[1]) + int(o[2]) == 16 for o in outs)  # and each saw all 16 settled
    with Store(store) as st:
        recs = list(st.records("s"))
        assert len(recs) == 16 and all(r.status == "done" and r.attempts == 1 for r in recs)
        assert st._db.execute("SELECT COUNT(*) FROM claims").fetchone() == (0,)


def test_claims_of_a_sweep_that_is_gone_are_taken_over(tmp_path):
    specs = [{"kind": "probe_py", "behaviour": "ok", "value": k, "seed": k} for k in range(4)]
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    with Store(tmp_path / "c.sqlite") as st:
        import socket
        for s in specs:
            st._db.execute("INSERT INTO claims VALUES (?,?,?,?,?)",
                           (spec_hash(s), "gone", socket.gethostname(), int(dead.stdout), 0.0 + 1e12))
        with make_executor(None, 2) as ex:
            stats = run_sweep(st, "c", specs, ex, batch_size=1, progress=False)
        assert (stats.done, stats.elsewhere) == (4, 0)


def test_empty_damaged_and_foreign_files_are_refused(tmp_path, capsys):
    empty = tmp_path / "empty.sqlite"
    empty.touch()
    with pytest.raises(DriverError, match="an empty file"):
        Store(empty)
    assert main(["status", "--store", str(empty)]) == 1
    assert "an empty file" in capsys.readouterr().err
    good = tmp_path / "good.sqlite"
    with Store(good) as st:
        for k in range(400):
            st.record("d", {"kind": "probe", "behaviour": "ok", "seed": k, "pad": "x" * 200}, "done", result={"k": k})
        st._db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    data = bytearray(good.read_bytes())
    page = 4096
    data[3 * page:5 * page] = b"\xa5" * (2 * page)     # two pages of the table's b-tree overwritten
    good.write_bytes(bytes(data))
    with pytest.raises(DriverError, match="damaged"):
        Store(good)
    for argv in (["status", "--store", str(good)], ["run", "--paper", "dv", "--sweep", "algebra", "--store", str(good), "--only", "kind=dv_section"]):
        assert main(argv) == 1
        err = capsys.readouterr().err
        assert "damaged" in err and "Traceback" not in err


@pytest.fixture
def read_only_store(tmp_path):
    """A results store on a read-only path: a read-only bind mount as root (who may write any
    file), a file without write permission otherwise."""
    src = tmp_path / "src"
    src.mkdir()
    with Store(src / "r.sqlite") as st:
        st.record("r", {"kind": "probe", "behaviour": "ok", "seed": 1}, "done", result={"v": 1})
    if os.geteuid() != 0:
        (src / "r.sqlite").chmod(0o444)
        src.chmod(0o555)
        yield src / "r.sqlite"
        src.chmod(0o755)
        return
    ro = tmp_path / "ro"
    ro.mkdir()
    if subprocess.run(["mount", "--bind", str(src), str(ro)], capture_output=True).returncode != 0:
        pytest.skip("cannot make a read-only path here (root without mount)")
    try:
        if subprocess.run(["mount", "-o", "remount,bind,ro", str(ro)], capture_output=True).returncode != 0:
            pytest.skip("cannot remount read-only here")
        yield ro / "r.sqlite"
    finally:
        subprocess.run(["umount", str(ro)], capture_output=True)


def test_a_read_only_store_is_read_and_not_written(read_only_store, capsys):
    assert main(["status", "--store", str(read_only_store)]) == 0
    assert "r: 1 done" in capsys.readouterr().out
    with Store(read_only_store, readonly=True) as st:
        assert st.get({"kind": "probe", "behaviour": "ok", "seed": 1}).result == {"v": 1}
    with pytest.raises(DriverError, match="read-only"):
        Store(read_only_store)


class _OtherSweepFinishes:
    """An executor that, when the first batch is submitted, records job ``target`` as another
    sweep would that claimed, ran and recorded it meanwhile (its claim is gone again)."""

    def __init__(self, inner, store_path, spec, code):
        self.inner, self.store_path, self.spec, self.code, self.fired = inner, store_path, spec, code, False
        self.workers = inner.workers

    def submit(self, fn, *args, **kw):
        if not self.fired:
            self.fired = True
            with Store(self.store_path) as other:
                other.record("other", self.spec, "done", result={"value": 3}, code=self.code)
        return self.inner.submit(fn, *args, **kw)

    def kill(self):
        self.inner.kill()


def test_a_job_another_sweep_recorded_meanwhile_is_not_run_again(tmp_path):
    from driver.provenance import code_group, code_version
    log = tmp_path / "runs.log"
    specs = [{"kind": "probe_py", "behaviour": "ok", "value": k, "seed": k, "log": str(log)} for k in range(5)]
    with Store(tmp_path / "m.sqlite") as st, make_executor(None, 1) as ex:
        spy = _OtherSweepFinishes(ex, tmp_path / "m.sqlite", specs[3], code_version(code_group("probe_py")))
        stats = run_sweep(st, "m", specs, spy, batch_size=1, progress=False, window=1)
        assert (stats.done, stats.elsewhere, stats.failed) == (4, 1, 0)
        assert sorted(log.read_text().split(), key=int) == ["0", "1", "2", "4"]
        assert st.get(specs[3]).sweep == "other"
