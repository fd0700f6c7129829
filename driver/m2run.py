"""Run one Macaulay2 script as a job: JSON spec in, JSON result out.

The spec is written to a file and read on the M2 side with M2's ``JSON``
package; no field of it is ever pasted into M2 source text.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path
from typing import Any

from .errors import DriverError, M2Failure, ToolMissing
from .procs import exit_text, kill_group, looks_like_memory, set_parent_death_signal

M2_SCRIPTS = Path(__file__).resolve().parent / "m2"


def m2_executable() -> str:
    exe = shutil.which("M2")
    if exe is None:
        raise ToolMissing("Macaulay2 (M2) is not installed or not on PATH; run `make deps`")
    return exe


def gfan_executable() -> str:
    exe = shutil.which("gfan")
    if exe is None:
        raise ToolMissing("gfan is not installed or not on PATH (Remark 5's universal Groebner basis runs it); "
                          "run `make deps` (Debian package gfan)")
    return exe


def m2_version() -> str:
    out = subprocess.run([m2_executable(), "--version"], capture_output=True, text=True, timeout=60)
    return out.stdout.strip()


def gfan_version() -> str:
    exe = shutil.which("gfan")
    if exe is None:
        return "not installed"
    out = subprocess.run([exe, "_version"], capture_output=True, text=True, timeout=60)
    # prints "Gfan version:" on one line and the version ("gfan0.6.2") on the next
    lines = [ln.strip() for ln in (out.stdout or out.stderr).splitlines() if ln.strip()]
    version = next((ln for ln in lines if ln.lower().startswith("gfan") and ":" not in ln), None)
    return version or (lines[0] if lines else "unknown")


#: the longest string a spec may hold: M2's JSON parser takes time quadratic in a string's length
#: (30 000 characters: 92 s), and a spec's strings are names, descriptors and paths
MAX_STRING = 1000


def check_spec(spec: Any, where: str = "spec") -> None:
    """Specs are plain JSON data.  Strings may hold any printable character (UTF-8 reaches M2 and
    comes back unchanged), but no quotes, backslashes or control characters: M2 1.21's
    ``fromJSON`` keeps escape sequences verbatim, so such a string would not reach M2 as written
    (it would still only be data, never code); and none longer than MAX_STRING."""
    if isinstance(spec, dict):
        for k, v in spec.items():
            if not isinstance(k, str):
                raise DriverError(f"{where}: keys must be strings, got {k!r}")
            check_spec(k, where)
            check_spec(v, f"{where}.{k}")
    elif isinstance(spec, list):
        for i, v in enumerate(spec):
            check_spec(v, f"{where}[{i}]")
    elif isinstance(spec, str):
        if '"' in spec or "\\" in spec:
            raise DriverError(f"{where}: string {spec!r} contains a quote or backslash; spec strings must be plain")
        if any(ord(c) < 32 or 127 <= ord(c) < 160 for c in spec):
            raise DriverError(f"{where}: string {spec!r} contains a control character; spec strings must be "
                              f"printable")
        if len(spec) > MAX_STRING:
            raise DriverError(f"{where}: a string of {len(spec)} characters; spec strings hold at most {MAX_STRING}")
    elif isinstance(spec, float) and not math.isfinite(spec):
        raise DriverError(f"{where}: {spec!r} is not a finite number (JSON has no NaN or Infinity)")
    elif not (spec is None or isinstance(spec, (bool, int, float))):
        raise DriverError(f"{where}: {spec!r} is not JSON data")


def _tail(text: str, lines: int = 30) -> str:
    """The last lines of M2's stderr, without its "--back trace--" lines (the error line names the problem)."""
    kept = [ln for ln in text.strip().splitlines() if not ln.rstrip().endswith("--back trace--")]
    return "\n".join(kept[-lines:])


def _preexec(memory_mb: int | None):
    """preexec_fn for the M2 process: it dies with its parent; its address space is capped."""
    def apply() -> None:
        set_parent_death_signal(signal.SIGKILL)
        if memory_mb is not None:
            import resource
            limit = int(memory_mb) * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    return apply


def run_script(script: str | Path, spec: dict[str, Any], timeout: float | None = 3600.0,
               memory_mb: int | None = None) -> dict[str, Any]:
    """Run ``M2 --script SCRIPT SPEC.json OUT.json`` and return the parsed OUT.json.

    ``memory_mb`` caps the M2 process's address space, ``timeout`` (None: none) its wall time.
    The driver waits for M2 itself to end (its output goes to files, so a child that keeps them
    open, such as a gfan started by M2, does not hold it), then kills whatever M2 left running.
    In a job process (driver/runner.py) M2 joins the job's process group, whose limits and
    cleanup are the job process's; called directly it leads a group of its own.  Raises
    :class:`M2Failure` (with ``reason`` one of ``timeout``, ``memory``, ``error``, ``no-json``,
    ``invalid-json``) when the job does not produce a result.
    """
    check_spec(spec)
    script = Path(script)
    if not script.is_absolute():
        script = M2_SCRIPTS / script
    if not script.exists():
        raise M2Failure(f"no such M2 script: {script}", "error")
    exe = m2_executable()
    in_job = "AVDRIVER_RUNNER_TMP" in os.environ
    with tempfile.TemporaryDirectory(prefix="avdriver-m2-") as tmp:
        spec_path, out_path = Path(tmp) / "spec.json", Path(tmp) / "out.json"
        spec_path.write_text(json.dumps(spec, ensure_ascii=False), encoding="utf-8")
        with open(Path(tmp) / "stdout", "wb") as out, open(Path(tmp) / "stderr", "wb") as err:
            proc = subprocess.Popen([exe, "--script", str(script), str(spec_path), str(out_path)],
                                    stdin=subprocess.DEVNULL, stdout=out, stderr=err, cwd=tmp,
                                    start_new_session=not in_job, preexec_fn=_preexec(memory_mb))
        group = os.getpgrp() if in_job else proc.pid
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            kill_group(group, keep=os.getpid())
            proc.wait()
            raise M2Failure(f"{script.name} timed out after {timeout:g} s", "timeout",
                            _tail((Path(tmp) / "stderr").read_text(errors="replace")))
        finally:
            kill_group(group, keep=os.getpid())    # what M2 left running (gfan), or all of it
        stderr = (Path(tmp) / "stderr").read_text(errors="replace")
        if proc.returncode != 0 and looks_like_memory(stderr):
            limit = memory_mb or os.environ.get("AVDRIVER_MEMORY_MB")
            raise M2Failure(f"{script.name} ran out of memory (limit {limit} MB), {exit_text(proc.returncode)}:"
                            f"\n{_tail(stderr)}",
                            "memory", _tail(stderr))
        if proc.returncode != 0:
            raise M2Failure(f"{script.name} {exit_text(proc.returncode)}:\n{_tail(stderr)}", "error", _tail(stderr))
        if not out_path.exists() or out_path.stat().st_size == 0:
            raise M2Failure(f"{script.name} wrote no JSON result", "no-json", _tail(stderr))
        try:
            return json.loads(out_path.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise M2Failure(f"{script.name} wrote invalid JSON: {exc}", "invalid-json", _tail(stderr))
