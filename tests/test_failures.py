"""What is left after a sweep or job is stopped: kill -9 of the driver, SIGINT, SIGTERM, timeouts,
crashes, memory limits.  Every process a test starts carries a tag in its environment, so that
"nothing left" means no process with the tag, whatever else runs on the machine."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
import uuid
from pathlib import Path

import pytest

from driver.executors import make_executor
from driver.jobs import run_batch
from driver.store import Store
from driver.sweep import run_sweep

ROOT = Path(__file__).resolve().parent.parent
TAG = "AVDRIVER_TEST_TAG"


def tagged(tag: str) -> list[tuple[int, str]]:
    """The live processes whose environment carries ``tag`` (pid, command line)."""
    out = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit() or int(p.name) == os.getpid():
            continue
        try:
            if f"{TAG}={tag}".encode() not in (p / "environ").read_bytes().split(b"\0"):
                continue
            stat = (p / "stat").read_text()
            if stat[stat.rindex(")") + 2] == "Z":
                continue
            out.append((int(p.name), (p / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")))
        except OSError:
            continue
    return out


def wait_until(predicate, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.1)
    return predicate()


@pytest.fixture
def env(tmp_path, monkeypatch):
    """A tag and a private TMPDIR for everything started from here (in-process or as a driver)."""
    tag = uuid.uuid4().hex
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv(TAG, tag)
    monkeypatch.setenv("TMPDIR", str(tmp))
    e = dict(os.environ, PYTHONPATH=str(ROOT))
    yield {"tag": tag, "tmp": tmp, "env": e}
    for pid, _ in tagged(tag):   # never leave one behind, even when the test fails
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def no_leftovers(env, seconds: float = 10) -> None:
    assert wait_until(lambda: not tagged(env["tag"]), seconds), tagged(env["tag"])
    assert wait_until(lambda: not list(env["tmp"].glob("avdriver-*")), seconds), list(env["tmp"].iterdir())


SWEEP = textwrap.dedent("""
    import signal
    import sys
    from driver.cli import _terminate     # the CLI's handling of SIGTERM and SIGINT
    from driver.executors import make_executor
    from driver.store import Store
    from driver.sweep import SweepInterrupted, run_sweep
    specs = {specs!r}
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, _terminate)
    try:
        with Store({store!r}) as st, make_executor(None, 2) as ex:
            run_sweep(st, "f", specs, ex, batch_size=1, progress=False)
    except SweepInterrupted as exc:
        print(exc, file=sys.stderr)
        sys.exit(130)
""")


def start_sweep(tmp_path, env, specs):
    store = tmp_path / "f.sqlite"
    script = tmp_path / "sweep.py"
    script.write_text(SWEEP.format(specs=specs, store=str(store)))
    proc = subprocess.Popen([sys.executable, str(script)], env=env["env"], stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    return proc, store, script


def done_count(store: Path) -> int:
    if not store.exists():
        return 0
    with Store(store) as st:
        return st.summary().get("f", {}).get("done", 0)


@pytest.mark.parametrize("target", ["driver", "group"])
def test_kill_minus_nine_of_the_driver_leaves_no_process(tmp_path, env, target):
    """M2 waiting for a child (as for gfan) and a Python job with a child of its own: kill -9 of
    the driver alone, or of its process group, and within seconds no job process, M2 or child
    is left, nor a folder."""
    specs = [{"kind": "probe", "behaviour": "hang", "seed": 1},
             {"kind": "probe_py", "behaviour": "spawn", "value": 300, "seed": 2}]
    proc, _, _ = start_sweep(tmp_path, env, specs)
    assert wait_until(lambda: sum(c.strip() == "sleep 600" for _, c in tagged(env["tag"])) == 2, 60), tagged(env["tag"])
    if target == "driver":
        os.kill(proc.pid, signal.SIGKILL)
    else:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    no_leftovers(env)


def test_sigint_stops_a_sweep_at_once_and_it_resumes(tmp_path, env):
    specs = [{"kind": "probe_py", "behaviour": "sleep", "value": 1, "seed": s} for s in range(16)]
    proc, store, script = start_sweep(tmp_path, env, specs)
    assert wait_until(lambda: done_count(store) >= 2, 60)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 5 and proc.returncode == 130, err
    assert "interrupted:" in err and "run the same command again to resume" in err
    first = done_count(store)
    assert 2 <= first < 16
    no_leftovers(env)
    again = subprocess.run([sys.executable, str(script)], env=env["env"], timeout=120)
    assert again.returncode == 0
    with Store(store) as st:
        recs = list(st.records("f"))
    assert len(recs) == 16 and all(r.status == "done" and r.attempts == 1 for r in recs)


def test_two_quick_sigterms_still_stop_a_sweep_at_once(tmp_path, env):
    """``timeout`` forwards its SIGTERM to the driver it already signalled: the second signal must
    not cut the cleanup short (it did: the driver then waited for the running M2 job to end)."""
    specs = [{"kind": "probe", "behaviour": "hang", "seed": s} for s in range(4)]
    proc, _, _ = start_sweep(tmp_path, env, specs)
    assert wait_until(lambda: sum(c.strip() == "sleep 600" for _, c in tagged(env["tag"])) == 2, 60)
    t0 = time.monotonic()
    proc.terminate()
    proc.terminate()
    proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 5 and proc.returncode == 130
    no_leftovers(env)


@pytest.mark.parametrize("how", ["sigterm", "timeout"])
def test_avdriver_job_stopped_by_sigterm_or_its_timeout_leaves_no_m2(env, how):
    spec = json.dumps({"kind": "probe", "behaviour": "hang", "seed": 1})
    args = [sys.executable, "-m", "driver", "job", spec] + (["--timeout", "2"] if how == "timeout" else [])
    proc = subprocess.Popen(args, env=env["env"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert wait_until(lambda: any("sleep 600" in c for _, c in tagged(env["tag"])), 60)
    t0 = time.monotonic()
    if how == "sigterm":
        proc.terminate()
    out, err = proc.communicate(timeout=30)
    if how == "sigterm":
        assert proc.returncode == 130 and time.monotonic() - t0 < 5, err
    else:
        assert proc.returncode == 3 and json.loads(out)["reason"] == "timeout"
    no_leftovers(env)


def test_m2_that_dies_with_a_live_child_ends_its_job_at_once(env):
    """M2 exits while its child (as a gfan would) keeps M2's output open: the job ends when M2
    does, and the child is killed."""
    t0 = time.monotonic()
    [o] = run_batch([{"kind": "probe", "behaviour": "orphan", "seed": 1}], timeout=120)
    assert time.monotonic() - t0 < 20
    assert (o["status"], o["reason"]) == ("failed", "error") and "exited with status 3" in o["error"]
    no_leftovers(env)


def test_python_jobs_have_time_and_memory_limits(env):
    t0 = time.monotonic()
    [o] = run_batch([{"kind": "probe_py", "behaviour": "spawn", "value": 60, "seed": 1}], timeout=2)
    assert (o["status"], o["reason"]) == ("timeout", "timeout") and time.monotonic() - t0 < 15
    [o] = run_batch([{"kind": "probe_py", "behaviour": "memory", "seed": 1}], memory_mb=300)
    assert (o["status"], o["reason"]) == ("failed", "memory")
    no_leftovers(env)


def test_a_fel_job_gets_the_limits_too(env):
    t0 = time.monotonic()
    [o] = run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 1, "count": 100000}], timeout=2)
    assert (o["status"], o["reason"]) == ("timeout", "timeout") and time.monotonic() - t0 < 15
    [o] = run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 1, "count": 10}], memory_mb=20)
    assert (o["status"], o["reason"]) == ("failed", "memory"), o
    no_leftovers(env)


def test_small_m2_memory_limits_are_memory_failures(env):
    for mb in (32, 150):
        [o] = run_batch([{"kind": "probe", "behaviour": "ok", "seed": 1}], memory_mb=mb)
        assert (o["status"], o["reason"]) == ("failed", "memory"), (mb, o)
    no_leftovers(env)


def test_a_crashed_job_process_fails_only_its_own_job(tmp_path, env):
    specs = [{"kind": "probe_py", "behaviour": "ok", "value": k, "seed": k} for k in range(6)]
    crash = {"kind": "probe_py", "behaviour": "kill", "seed": 99}
    with Store(tmp_path / "c.sqlite") as st, make_executor(None, 2) as ex:
        stats = run_sweep(st, "c", specs[:3] + [crash] + specs[3:], ex, batch_size=1, progress=False)
        assert (stats.done, stats.failed) == (6, 1)
        rec = st.get(crash)
        assert rec.reason == "crashed" and "was killed by signal 9 (SIGKILL)" in rec.error
    no_leftovers(env)
