"""Run one Macaulay2 script as a job: JSON spec in, JSON result out.

The spec is written to a file and read on the M2 side with M2's ``JSON``
package; no field of it is ever pasted into M2 source text.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path
from typing import Any

from .errors import DriverError, M2Failure, ToolMissing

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


def check_spec(spec: Any, where: str = "spec") -> None:
    """Specs are plain JSON data.  Strings may not contain quotes or backslashes:
    M2 1.21's ``fromJSON`` keeps escape sequences verbatim, so such a string would
    not reach M2 as written (it would still only be data, never code)."""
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
    elif not (spec is None or isinstance(spec, (bool, int, float))):
        raise DriverError(f"{where}: {spec!r} is not JSON data")


def _tail(text: str, lines: int = 30) -> str:
    return "\n".join(text.strip().splitlines()[-lines:])


def _limit_memory(memory_mb: int | None):
    """preexec_fn for the M2 process: cap its address space (RLIMIT_AS)."""
    if memory_mb is None:
        return None

    def apply() -> None:
        import resource
        limit = int(memory_mb) * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    return apply


def run_script(script: str | Path, spec: dict[str, Any], timeout: float = 3600.0,
               memory_mb: int | None = None) -> dict[str, Any]:
    """Run ``M2 --script SCRIPT SPEC.json OUT.json`` and return the parsed OUT.json.

    ``memory_mb`` caps the M2 process's address space.  Raises :class:`M2Failure`
    (with ``reason`` one of ``timeout``, ``memory``, ``error``, ``no-json``,
    ``invalid-json``) when the job does not produce a result.
    """
    check_spec(spec)
    script = Path(script)
    if not script.is_absolute():
        script = M2_SCRIPTS / script
    if not script.exists():
        raise M2Failure(f"no such M2 script: {script}", "error")
    exe = m2_executable()
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="avdriver-") as tmp:
        spec_path = Path(tmp) / "spec.json"
        out_path = Path(tmp) / "out.json"
        spec_path.write_text(json.dumps(spec))
        proc = subprocess.Popen([exe, "--script", str(script), str(spec_path), str(out_path)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=env, cwd=tmp, start_new_session=True,
                                preexec_fn=_limit_memory(memory_mb))
        try:
            stdout, stderr = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            stdout, stderr = proc.communicate()
            raise M2Failure(f"{script.name} timed out after {timeout:g} s", "timeout", _tail(stderr))
        if proc.returncode != 0 and ("out of memory" in stderr or "GC Warning: Out of Memory" in stderr
                                     or "std::bad_alloc" in stderr):
            raise M2Failure(f"{script.name} ran out of memory (limit {memory_mb} MB):\n{_tail(stderr)}",
                            "memory", _tail(stderr))
        if proc.returncode != 0:
            raise M2Failure(f"{script.name} exited with status {proc.returncode}:\n{_tail(stderr)}",
                            "error", _tail(stderr))
        if not out_path.exists() or out_path.stat().st_size == 0:
            raise M2Failure(f"{script.name} wrote no JSON result", "no-json", _tail(stderr))
        try:
            return json.loads(out_path.read_text())
        except json.JSONDecodeError as exc:
            raise M2Failure(f"{script.name} wrote invalid JSON: {exc}", "invalid-json", _tail(stderr))
