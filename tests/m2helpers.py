"""Helpers for the pytest suites that run Macaulay2 directly."""

from __future__ import annotations

import concurrent.futures as cf
import shutil
import subprocess

from driver import REPO_ROOT


def m2_run(package: str, preamble: str, code: str, timeout: float = 300) -> tuple[int, str]:
    """Run `code` after loading `package` from the checkout and `preamble`; (exit code, output)."""
    pkg = REPO_ROOT / f"{package}.m2"
    prog = f'needsPackage("{package}", FileName => "{pkg}"); {preamble}; {code}; exit 0'
    out = subprocess.run([shutil.which("M2"), "-q", "--stop", "--silent", "-e", prog],
                         capture_output=True, text=True, timeout=timeout)
    return out.returncode, out.stdout + out.stderr


def m2_errors(package: str, preamble: str, codes: list[str]) -> dict[str, tuple[int, str]]:
    """Each code snippet in its own M2 process (two at a time)."""
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        return dict(zip(codes, pool.map(lambda c: m2_run(package, preamble, c), codes)))


def first_error_line(out: str) -> str:
    return next(line for line in out.splitlines() if "error:" in line)


def job_results(specs: list[dict], timeout: float = 900) -> list[dict]:
    """The results of driver job specs run as one batch (each must succeed and have its kind's
    schema, driver/schemas.py)."""
    from driver.jobs import run_batch
    from driver.schemas import validate_result
    outs = run_batch(specs, timeout=timeout)
    bad = [(o["spec"], o["error"]) for o in outs if o["status"] != "done"]
    assert not bad, bad
    for o in outs:
        validate_result(o["spec"]["kind"], o["result"])
    return [o["result"] for o in outs]
