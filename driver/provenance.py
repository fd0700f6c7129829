"""Where a result came from: commit, tool versions, profile, seeds, date."""

from __future__ import annotations

import datetime as _dt
import platform
import subprocess
import sys
from typing import Any

from . import REPO_ROOT
from .m2run import gfan_version, m2_version


def git_commit() -> str:
    try:
        head = subprocess.run(["git", "-C", str(REPO_ROOT), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=30).stdout.strip()
        # the reports being written are not a change of the code that computed them
        dirty = subprocess.run(["git", "-C", str(REPO_ROOT), "status", "--porcelain", "--untracked-files=no",
                                "--", ".", ":(exclude)tables/reproduced"],
                               capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if not head:
        return "unknown"
    return head + ("+uncommitted changes" if dirty else "")


CODE_FILES = ["DistortionVarieties.m2", "DistortionVarieties/*.m2", "RigidMultiview.m2", "RigidMultiview/*.m2",
              "driver/m2/*.m2",
              # the numpy jobs: solver, its template, scenes
              "driver/minimal.py", "driver/scenes.py", "driver/feljobs.py",
              "driver/interp.py", "driver/modp.py", "driver/interpjobs.py", "driver/data/*.json"]


def code_version() -> str:
    """A hash of the code that computes the results: the M2 packages and job scripts, and the
    numpy solver with its template and scene generator."""
    import hashlib
    h = hashlib.sha256()
    for pattern in CODE_FILES:
        for path in sorted(REPO_ROOT.glob(pattern)):
            h.update(path.relative_to(REPO_ROOT).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def provenance(profile: str, seeds: list[int], command: str) -> dict[str, Any]:
    return {
        "command": command,
        "profile": profile,
        "seeds": seeds,
        "git_commit": git_commit(),
        "code_version": code_version(),
        "m2_version": m2_version(),
        "gfan_version": gfan_version(),
        "python": sys.version.split()[0],
        "machine": f"{platform.system()} {platform.machine()}",
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }
