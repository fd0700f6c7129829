"""Job kinds for testing the driver itself (never part of a paper's sweep).

They run only where the environment variable ``AVDRIVER_TEST_KINDS`` is "1" (see
:func:`driver.jobs.kinds`): the test suite sets it, and so does ``make bench`` for the
driver-overhead measurement.

``probe`` (driver/m2/probe.m2): {"behaviour": B, "value": k, "seed": s}, with B one of "ok",
"error", "crash", "sleep", "no-json", "invalid-json", "memory", "echo", "orphan", "hang" (see the
script), or, before M2 starts: "die" (the job process ends, as a crash would) and "kill-parent"
(it kills its parent, a Dask worker: only for Dask tests), with a "marker" path only the first time.

``probe_py`` (a Python kind): {"behaviour": B, "value": k, "seed": s}, B one of "ok" (result
{"value": k}), "sleep" (k seconds), "memory" (allocate until MemoryError), "kill" (the job
process kills itself with SIGKILL), "spawn" (start a ``sleep`` child, then sleep k seconds: the
child is what a timeout must also kill), "print" (noise on stdout, then ok), "error"; with a
"log" path each run appends its seed there.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from typing import Any

from .jobs import Kind


def _once(spec: dict[str, Any]) -> bool:
    marker = spec.get("marker")
    if marker is not None and os.path.exists(marker):
        return False
    if marker is not None:
        open(marker, "w").close()
    return True


def _before_m2(specs: list[dict[str, Any]]) -> None:
    for s in specs:
        if s["behaviour"] == "die" and _once(s):
            os._exit(17)
        if s["behaviour"] == "kill-parent" and _once(s):
            os.kill(os.getppid(), signal.SIGKILL)
            time.sleep(60)


def _pyprobe(spec: dict[str, Any]) -> Any:
    b, k = spec["behaviour"], spec.get("value", 0)
    if "log" in spec:   # one line per run: how often a job ran
        with open(spec["log"], "a") as f:
            f.write(f"{spec.get('seed')}\n")
    if b == "sleep":
        time.sleep(k)
    elif b == "memory":
        hoard = []
        while True:
            hoard.append(bytearray(50 * 2**20))
    elif b == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    elif b == "spawn":
        subprocess.Popen(["sleep", "600"])
        time.sleep(k)
    elif b == "print":
        print("noise on stdout {\"end\": true}", flush=True)
    elif b == "error":
        raise ValueError(f"probe_py: failing on purpose (value {k})")
    return {"value": k, "pid": os.getpid()}


TEST_KINDS: dict[str, Kind] = {
    "probe": Kind("probe", {"behaviour": str}, "probe.m2", before_batch=_before_m2,
                  optional=("value", "seed", "text", "marker")),
    "probe_py": Kind("probe_py", {"behaviour": str}, batchable=False, python=_pyprobe, optional=("value", "seed", "log")),
}
