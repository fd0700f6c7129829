"""Executors behind one ``concurrent.futures`` interface.

* local: one job process per core (:class:`driver.runners.LocalExecutor`, the default);
* Dask distributed: ``--scheduler ADDRESS`` (e.g. ``tcp://host:8786``); jobs are
  submitted through ``Client.get_executor``, which is a ``concurrent.futures.Executor``.

Either way the jobs run in job processes (driver/runner.py) that die with their parent.  A batch
whose Dask worker dies is retried by Dask on another worker (``allowed_failures``); if it keeps
killing workers, its future raises and the sweep records it as failed.
"""

from __future__ import annotations

import contextlib
import os
from concurrent.futures import Executor
from typing import Iterator

from .errors import DriverError


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


@contextlib.contextmanager
def make_executor(scheduler: str | None = None, workers: int | None = None,
                  connect_timeout: float = 10.0) -> Iterator[Executor]:
    """A context manager yielding an executor: local process pool or a Dask cluster."""
    if scheduler is None:
        from .runners import LocalExecutor
        pool = LocalExecutor(workers or default_workers())
        try:
            yield pool
        except BaseException:   # an interrupt anywhere: the running jobs go, nothing waits for them
            pool.kill()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        return
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - dask is a dependency
        raise DriverError("--scheduler needs Dask distributed; run `make deps`") from exc
    try:
        client = Client(scheduler, timeout=connect_timeout)
    except (OSError, TimeoutError) as exc:
        raise DriverError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc
    try:
        # pure=False: the same spec submitted twice (a retry) must run again
        yield client.get_executor(pure=False)
    finally:
        client.close()
