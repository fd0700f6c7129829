"""The command line: help on every sub-command, clear errors with non-zero exit."""

import subprocess
import sys

import pytest

from driver.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "driver", *args], capture_output=True, text=True)


@pytest.mark.parametrize("sub", [[], ["reproduce"], ["bench"]])
def test_help(sub):
    out = run(*sub, "--help")
    assert out.returncode == 0 and "usage" in out.stdout


def test_unknown_profile_is_an_error():
    out = run("reproduce", "--profile", "huge")
    assert out.returncode != 0 and "invalid choice" in out.stderr


def test_missing_m2_says_make_deps(monkeypatch, capsys, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    rc = main(["reproduce", "--out", str(tmp_path / "out")])
    assert rc != 0
    assert "make deps" in capsys.readouterr().err
