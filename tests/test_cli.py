"""The command line: help on every sub-command, clear errors with non-zero exit."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from driver import REPO_ROOT as REPO
from driver.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "driver", *args], capture_output=True, text=True)


@pytest.mark.parametrize("sub", [[], ["run"], ["status"], ["retry"], ["report"], ["reproduce"], ["job"], ["template"], ["bench"]])
def test_help(sub):
    out = run(*sub, "--help")
    assert out.returncode == 0 and "usage" in out.stdout


def test_unknown_profile_is_an_error():
    out = run("reproduce", "--profile", "huge")
    assert out.returncode != 0 and "invalid choice" in out.stderr


def test_missing_m2_says_make_deps(monkeypatch, capsys, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    rc = main(["reproduce", "--out", str(tmp_path / "out"), "--store", str(tmp_path / "s.sqlite")])
    assert rc != 0
    assert "make deps" in capsys.readouterr().err


def test_unknown_paper_is_an_error():
    out = run("run", "--paper", "xyz")
    assert out.returncode != 0 and "invalid choice" in out.stderr


def test_sweeps_of_a_paper(tmp_path, capsys):
    """DV has three sweeps (its algebra, the f+E+lambda solver experiments, the minimal solvers of
    Tables 1-2), RM one; asking for
    a sweep a paper does not have, or for the old paper name fel, is a clear error."""
    from driver.errors import DriverError
    from driver.papers import paper_sweeps
    assert [s.name for s in paper_sweeps("dv")] == ["dv", "fel", "mp"]
    assert [s.name for s in paper_sweeps("dv", "minimal")] == ["mp"]
    assert [s.name for s in paper_sweeps("dv", "solver")] == ["fel"] and [s.name for s in paper_sweeps("rm")] == ["rm"]
    with pytest.raises(DriverError, match="DV's solver sweep: use --paper dv --sweep solver"):
        paper_sweeps("fel")
    rc = main(["run", "--paper", "rm", "--sweep", "solver", "--store", str(tmp_path / "s.sqlite")])
    assert rc == 1 and "paper 'rm' has no sweep 'solver'" in capsys.readouterr().err
    assert not (tmp_path / "s.sqlite").exists()
    out = run("run", "--paper", "fel")
    assert out.returncode != 0 and "invalid choice" in out.stderr


def test_malformed_job_specs(capsys):
    assert main(["job", "{not json"]) == 1
    assert "malformed spec: not JSON" in capsys.readouterr().err
    assert main(["job", '{"kind": "rm", "n": 2}']) == 1
    assert "needs field" in capsys.readouterr().err
    # an unknown rigidMultiviewIdeal strategy and a bad job timeout are refused before M2 starts
    assert main(["job", '{"kind": "rm", "n": 3, "seed": 1, "field": 32003, "options": {"strategy": "Fast"}}']) == 1
    assert "unknown strategy 'Fast' for kind 'rm'" in capsys.readouterr().err
    assert main(["job", '{"kind": "probe", "behaviour": "ok", "seed": 1, "timeout": -1}']) == 1
    assert "field 'timeout' must be a positive, finite number" in capsys.readouterr().err


def test_job_prints_the_outcome(capsys):
    assert main(["job", '{"kind": "probe", "behaviour": "ok", "value": 3, "seed": 1}']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "done" and out["result"]["square"] == 9
    assert main(["job", '{"kind": "probe", "behaviour": "error"}']) == 3


def test_unreachable_scheduler_exits_non_zero(tmp_path):
    out = run("run", "--paper", "dv", "--store", str(tmp_path / "s.sqlite"), "--scheduler", "tcp://127.0.0.1:1")
    assert out.returncode == 1 and "cannot reach the Dask scheduler" in out.stderr


def test_status_and_report_need_a_store(tmp_path):
    out = run("status", "--store", str(tmp_path / "none.sqlite"))
    assert out.returncode == 1 and "no results store" in out.stderr
    out = run("report", "--paper", "rm", "--store", str(tmp_path / "none.sqlite"), "--out", str(tmp_path))
    assert out.returncode == 1 and "no results store" in out.stderr


def test_incompatible_store_exits_non_zero(tmp_path):
    import sqlite3
    p = tmp_path / "s.sqlite"
    db = sqlite3.connect(p)
    db.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)")
    db.execute("INSERT INTO meta VALUES ('schema_version', '0')")
    db.commit()
    db.close()
    out = run("status", "--store", str(p))
    assert out.returncode == 1 and "schema version 0" in out.stderr


def test_status_lists_failed_jobs_with_a_recompute_command(tmp_path):
    from driver.store import Store
    p = tmp_path / "s.sqlite"
    with Store(p) as st:
        st.record("rm-quick", {"kind": "rm", "n": 2, "seed": 5, "field": 32003}, "timeout",
                  reason="timeout", error="rm_tables.m2 timed out after 3 s")
        st.record("rm-quick", {"kind": "rm", "n": 2, "seed": 6, "field": 32003}, "done", result={})
    out = run("status", "--store", str(p))
    assert out.returncode == 0
    assert "rm-quick: 1 done, 1 timeout" in out.stdout
    assert "python3 -m driver job '{\"field\":32003,\"kind\":\"rm\",\"n\":2,\"seed\":5}'" in out.stdout


def _prefix_without_gfan(tmp_path: Path) -> Path:
    """A copy of M2's prefix without gfan: M2 finds its files, and its programs, relative to the
    directory it was started from (bin/../share/Macaulay2, ...), and gfan sits next to M2.
    Returns its bin directory."""
    import shutil
    m2 = Path(shutil.which("M2")).resolve()
    prefix = tmp_path / "prefix"
    bindir = prefix / "bin"
    bindir.mkdir(parents=True)
    for entry in m2.parent.parent.iterdir():
        if entry.name != "bin":
            (prefix / entry.name).symlink_to(entry)
    for f in m2.parent.iterdir():   # everything M2's start-up script needs (dirname, ...), but no gfan
        if f.name != "gfan":
            (bindir / f.name).symlink_to(f)
    return bindir


def _m2_in(bindir: Path, tmp_path: Path, code: str):
    import subprocess
    script = tmp_path / "gfancheck.m2"
    script.write_text(code + "\n")
    # M2 started through the link (M2 also looks for programs next to its own binary)
    return subprocess.run([str(bindir / "M2"), "--script", str(script)], capture_output=True, text=True,
                          env={"PATH": str(bindir), "HOME": str(tmp_path)}, timeout=300)


TROPICAL_CALL = ('needsPackage("DistortionVarieties", FileName => "' + str(REPO / "DistortionVarieties.m2") + '"); '
                 'R = QQ[a,b,c]; tropicalFan ideal(a + b + c)')


def test_missing_or_old_gfan_tropical(tmp_path):
    """tropicalFan without gfan says how to install it; with a gfan older than 0.6 it says so."""
    bindir = _prefix_without_gfan(tmp_path)
    out = _m2_in(bindir, tmp_path, TROPICAL_CALL)
    assert out.returncode != 0 and "gfan not found on the PATH; install it with `make deps`" in out.stderr, out.stderr
    fake = bindir / "gfan"
    fake.write_text("#!/bin/sh\necho 'Gfan version:'\necho 'gfan0.5'\n")
    fake.chmod(0o755)
    out = _m2_in(bindir, tmp_path, TROPICAL_CALL)
    assert out.returncode != 0 and "gfan is too old (0.5); version 0.6 or newer" in out.stderr, out.stderr


def test_missing_gfan_says_make_deps(monkeypatch, capsys, tmp_path):
    """With M2 on PATH but not gfan, the DV reproduction (Table 4 runs gfan) and the full RM one
    (Remark 5) stop before any job with a message naming gfan and `make deps`; and the package
    itself says the same."""
    bindir = _prefix_without_gfan(tmp_path)
    monkeypatch.setenv("PATH", str(bindir))
    for paper, profile in (("dv", "quick"), ("rm", "full")):
        rc = main(["reproduce", "--paper", paper, "--profile", profile, "--out", str(tmp_path / "out"),
                   "--store", str(tmp_path / "s.sqlite")])
        err = capsys.readouterr().err
        assert rc != 0 and "gfan" in err and "make deps" in err
        assert not (tmp_path / "out").exists()
    out = _m2_in(bindir, tmp_path, 'needsPackage("RigidMultiview", FileName => "' + str(REPO / "RigidMultiview.m2")
                 + '"); R = ZZ/101[a,b]; groebnerFanDegrees ideal(a*b)')
    assert out.returncode != 0 and "gfan not found; install it with `make deps`" in out.stderr, out.stderr


@pytest.mark.parametrize("only, msg", [("nn=5", "no job of rm-full has the field(s) nn"),
                                       ("n5", "expected FIELD=VALUE"),
                                       ("seed=99999", "selects none of the")])
def test_bad_only_selection_is_an_error_before_any_job(tmp_path, only, msg):
    for sub in ("run", "reproduce", "report", "retry"):
        store = tmp_path / f"{sub}.sqlite"
        if sub in ("report", "retry"):
            from driver.store import Store
            Store(store).close()
        out = run(sub, "--paper", "rm", "--profile", "full", "--only", only, "--store", str(store))
        assert out.returncode == 1 and msg in out.stderr, (sub, out.stderr)
        assert "Traceback" not in out.stderr
