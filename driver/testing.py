"""Job kinds for testing the driver itself (never part of a paper's sweep).

They run only where the environment variable ``AVDRIVER_TEST_KINDS`` is "1" (see
:func:`driver.jobs.kinds`): the test suite sets it, and so does ``make bench`` for the
driver-overhead measurement.

``probe`` (driver/m2/probe.m2): {"behaviour": B, "value": k, "seed": s}, with B one of "ok",
"error", "crash", "sleep", "no-json", "invalid-json", "memory", "echo" (see the script), or
"die": the worker process itself ends before M2 starts (as a crash or an OOM kill of the worker
would); with a "marker" path only the first time.
"""

from __future__ import annotations

import os
from typing import Any

from .jobs import Kind


def _worker_death(specs: list[dict[str, Any]]) -> None:
    for s in specs:
        if s["behaviour"] == "die":
            marker = s.get("marker")
            if marker is None or not os.path.exists(marker):
                if marker is not None:
                    open(marker, "w").close()
                os._exit(17)


TEST_KINDS: dict[str, Kind] = {
    "probe": Kind("probe", {"behaviour": str}, "probe.m2", before_batch=_worker_death),
}
