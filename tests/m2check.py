#!/usr/bin/env python3
"""Run the Macaulay2 side of the test suite.

For each package: every ``TEST ///`` block runs as ``check(k, pkg)`` in its own
fresh M2 process, and the package is installed with ``installPackage`` into a
temporary prefix with ``RunExamples => true`` so that every documentation
example runs and a failing one, or any documentation warning, fails the suite.  Prints one line per test and
the closing line ``M2 check: N passed, N failed``; exits non-zero on failure.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_PACKAGES = ["AlgebraicVision", "DistortionVarieties", "RigidMultiview"]
#: the installs' relative lengths (every example runs): the longest starts first
INSTALL_ORDER = {"RigidMultiview": 3, "DistortionVarieties": 2, "AlgebraicVision": 1}


def m2() -> str:
    exe = shutil.which("M2")
    if exe is None:
        sys.exit("m2check: Macaulay2 (M2) not found; run `make deps`")
    return exe


def load(pkg: str) -> str:
    return f'needsPackage("{pkg}", FileName => "{REPO / (pkg + ".m2")}")'


def run_m2(code: str, timeout: float, cwd: str) -> tuple[int, str]:
    try:
        proc = subprocess.run([m2(), "-q", "--stop", "--silent", "-e", code + "; exit 0"],
                              capture_output=True, text=True, timeout=timeout, cwd=cwd)
    except subprocess.TimeoutExpired as exc:
        out = (exc.stdout or b"").decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        return 124, out + f"\n(timed out after {timeout:g} s)"
    return proc.returncode, proc.stdout + proc.stderr


def count_tests(pkg: str, cwd: str) -> int:
    rc, out = run_m2(load(pkg) + '; print("NTESTS=" | toString(#keys tests "' + pkg + '"))', 300, cwd)
    for line in out.splitlines():
        if line.startswith("NTESTS="):
            return int(line.split("=")[1])
    sys.exit(f"m2check: cannot load {pkg}:\n{out}")


def run_test(pkg: str, k: int, timeout: float) -> tuple[str, int, bool, float, str]:
    with tempfile.TemporaryDirectory(prefix=f"m2check-{pkg}-{k}-") as tmp:
        t0 = time.monotonic()
        rc, out = run_m2(load(pkg) + f'; check({k}, "{pkg}", Verbose => true)', timeout, tmp)
        return pkg, k, rc == 0, time.monotonic() - t0, out


def install_docs(pkg: str, timeout: float) -> tuple[bool, float, str]:
    with tempfile.TemporaryDirectory(prefix=f"m2install-{pkg}-") as tmp:
        t0 = time.monotonic()
        code = (f'installPackage("{pkg}", FileName => "{REPO / (pkg + ".m2")}", InstallPrefix => "{tmp}/", '
                'RunExamples => true, IgnoreExampleErrors => false, CheckDocumentation => true, MakeInfo => false)')
        rc, out = run_m2(code, timeout, tmp)
        # a documentation warning (undocumented option, node missing from the menu) fails too
        warnings = [line for line in out.splitlines() if "-- warning:" in line]
        return rc == 0 and not warnings, time.monotonic() - t0, out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("packages", nargs="*", default=DEFAULT_PACKAGES)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--timeout", type=float, default=600.0, help="per test, seconds")
    ap.add_argument("--no-docs", action="store_true", help="skip installPackage with examples")
    args = ap.parse_args()
    passed = failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        jobs = [(pkg, k) for pkg in args.packages for k in range(count_tests(pkg, tmp))]
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        # the installs first, the longest (RigidMultiview's examples) first of all: started last,
        # they ran alone at the end while the other core idled
        docs = {} if args.no_docs else {pool.submit(install_docs, pkg, 3 * args.timeout): pkg
                                        for pkg in sorted(args.packages, key=lambda p: INSTALL_ORDER.get(p, 0), reverse=True)}
        futures = [pool.submit(run_test, pkg, k, args.timeout) for pkg, k in jobs]
        results = [(f"{pkg} TEST #{k}", *rest) for pkg, k, *rest in (f.result() for f in futures)]
        if not args.no_docs:
            results += [(f"{pkg} installPackage with examples", *fut.result()) for fut, pkg in docs.items()]
        for label, ok, secs, out in results:
            print(f"{'PASSED' if ok else 'FAILED'} {label} ({secs:.1f} s)", flush=True)
            if not ok:
                print("\n".join(out.strip().splitlines()[-40:]), flush=True)
        passed = sum(1 for r in results if r[1])
        failed = len(results) - passed
    print(f"M2 check: {passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
