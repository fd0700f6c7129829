"""The job process: ``python3 -m driver.runner PARENT_PID`` runs batches of job specs sent to it
by the driver (driver/runners.py), one JSON line per batch on stdin, and answers with JSON lines on
stdout: ``{"outcome": ...}`` per finished job, or ``{"failure": ...}`` for a batch whose M2
process failed as a whole, then ``{"end": true}``.

It leads a process group of its own, with everything it starts (M2, gfan), and that group dies
with it: when its parent (the driver, or a Dask worker) is gone (EOF on stdin, a changed parent
pid, SIGTERM / SIGHUP), it kills the rest of its group, removes its temporary folder if the
parent could not, and exits.  Output of the jobs themselves goes to stderr, never into the
protocol.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import sys
import threading
import time
from typing import Any, NoReturn, TextIO

from .procs import kill_group

#: how often the watchdog looks for its parent, seconds
WATCH_INTERVAL = 0.2


def _die(code: int, remove_tmp: bool) -> NoReturn:
    kill_group(os.getpgrp(), keep=os.getpid())
    tmp = os.environ.get("AVDRIVER_RUNNER_TMP")
    if remove_tmp and tmp:
        shutil.rmtree(tmp, ignore_errors=True)
    os._exit(code)


def _watch(parent: int) -> None:
    while True:
        if os.getppid() != parent:
            _die(1, remove_tmp=True)
        time.sleep(WATCH_INTERVAL)


def _send(out: TextIO, message: dict[str, Any]) -> None:
    out.write(json.dumps(message) + "\n")
    out.flush()


def main(argv: list[str]) -> int:
    parent = int(argv[1])
    if os.getppid() != parent:  # the parent ended before we started
        _die(1, remove_tmp=True)
    proto = os.fdopen(os.dup(1), "w", encoding="utf-8")
    os.dup2(2, 1)   # a job's prints go to stderr
    for sig in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT):
        signal.signal(sig, lambda *_: _die(1, remove_tmp=True))
    threading.Thread(target=_watch, args=(parent,), daemon=True).start()
    from .jobs import execute
    for line in sys.stdin:
        request = json.loads(line)
        for message in execute(request["specs"]):
            _send(proto, message)
        _send(proto, {"end": True})
    # stdin closed: the driver is done with us, or gone (then nobody else removes the folder)
    _die(0, remove_tmp=os.getppid() != parent)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
