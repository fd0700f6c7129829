"""Run a sweep: many job specs through an executor into the store, resumably.

Jobs already ``done`` in the store are skipped; the others are batched, submitted,
and each outcome is written to the store as soon as its batch returns, so a
driver killed mid-sweep loses at most the batches that were running (their job
processes die with it, see driver/runner.py).
"""

from __future__ import annotations

import sys
import time
import uuid
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass
from typing import Any

from .errors import DriverError
from .jobs import make_batches, outcome, run_batch, validate
from .provenance import code_group, code_version, current_codes
from .store import Store, spec_hash


@dataclass
class SweepStats:
    total: int = 0
    skipped: int = 0
    done: int = 0
    failed: int = 0
    elsewhere: int = 0   # run meanwhile by another sweep on the same store

    def __add__(self, other: "SweepStats") -> "SweepStats":
        return SweepStats(self.total + other.total, self.skipped + other.skipped, self.done + other.done,
                          self.failed + other.failed, self.elsewhere + other.elsewhere)

    def line(self) -> str:
        return (f"{self.total} jobs: {self.skipped} already in the store, {self.done} done now, "
                f"{self.failed} failed" + (f", {self.elsewhere} by another sweep" if self.elsewhere else ""))


class SweepInterrupted(DriverError):
    """Ctrl-C or SIGTERM stopped a sweep: the finished jobs are in the store, the rest is not."""

    def __init__(self, stats: SweepStats, left: int) -> None:
        super().__init__(f"interrupted: {stats.done} job(s) done now, {stats.failed} failed, {left} not run "
                         f"(every finished result is in the store; run the same command again to resume)")
        self.stats = stats


def run_sweep(store: Store, sweep: str, specs: list[dict[str, Any]], executor: Executor, *,
              batch_size: int = 10, timeout: float = 3600.0, memory_mb: int | None = None,
              progress: bool = True, label: str | None = None, window: int | None = None) -> SweepStats:
    """Run the specs not yet done into the store.  At most ``window`` batches are submitted at a
    time (default: four per worker of a local pool, else 64), so that an interruption
    (KeyboardInterrupt: Ctrl-C, or SIGTERM through the CLI) stops at once: the executor's
    running jobs are killed (``executor.kill()`` where it has one), nothing queued runs, and
    :class:`SweepInterrupted` says what is left.

    A batch's jobs are claimed in the store when it is submitted (Store.claim); jobs another
    live sweep holds are left to it and waited for at the end, and taken over if that sweep
    goes away without recording them.  So two sweeps on one store share the work."""
    for s in specs:
        validate(s)
    unique = {spec_hash(s): s for s in specs}
    # results of other code do not count as done: per kind, of the files its group depends on
    # (provenance.CODE_GROUPS); a result is recorded with its group's code version
    codes = current_codes()
    groups = {h: code_group(s["kind"]) for h, s in unique.items()}
    code = {g: code_version(g) for g in set(groups.values())}
    done = set().union(*(store.done_hashes([h for h in unique if groups[h] == g], codes[g]) for g in code))
    pending = [s for h, s in unique.items() if h not in done]
    stats = SweepStats(total=len(unique), skipped=len(done))
    batches = make_batches(pending, batch_size)
    bar = _progress(len(unique), len(done), label or sweep, progress)
    width = window or 4 * getattr(executor, "workers", 16)

    def record(outcomes: list[dict[str, Any]]) -> None:
        for o in outcomes:
            store.record(sweep, o["spec"], o["status"], result=o["result"], reason=o["reason"],
                         error=o["error"], seconds=o["seconds"], m2_version=o["m2_version"],
                         code=code[code_group(o["spec"]["kind"])])
            if o["status"] == "done":
                stats.done += 1
            else:
                stats.failed += 1
        bar.update(len(outcomes))

    def submit(batch: list[dict[str, Any]]) -> Future:
        return executor.submit(run_batch, batch, timeout, memory_mb, code=code)

    owner, started = uuid.uuid4().hex, time.time()
    queue = list(reversed(batches))
    running: dict[Future, list[dict[str, Any]]] = {}
    lost: list[tuple[list[dict[str, Any]], Exception]] = []
    deferred: dict[str, dict[str, Any]] = {}     # claimed by another sweep when we came to them
    renewed = time.monotonic()

    def settle() -> None:
        """The deferred jobs the other sweep has finished count as its; those it dropped go back
        into the queue."""
        others = store.claimed_elsewhere(deferred, owner)
        for h in [h for h in deferred if h not in others]:
            rec = store.get(deferred[h])
            current = rec is not None and rec.code == code[groups[h]] and (rec.status == "done" or
                                                                           rec.finished >= started)
            spec = deferred.pop(h)
            if current:
                stats.elsewhere += 1
                bar.update(1)
            else:
                queue.insert(0, [spec])

    try:
        while queue or running or deferred:
            while queue and len(running) < width:
                b = queue.pop()
                mine = store.claim([spec_hash(x) for x in b], owner, since=started)
                deferred.update({spec_hash(x): x for x in b if spec_hash(x) not in mine})
                b = [x for x in b if spec_hash(x) in mine]
                if b:
                    running[submit(b)] = b
            if not running:
                if deferred:   # only the other sweep's jobs are left: wait for them
                    time.sleep(1.0)
                    settle()
                continue
            finished, _ = wait(running, timeout=30, return_when=FIRST_COMPLETED)
            if time.monotonic() - renewed > 30:
                store.renew(owner)
                renewed = time.monotonic()
            if deferred and not queue:
                settle()
            for fut in finished:
                batch = running.pop(fut)
                try:
                    record(fut.result())
                except DriverError:
                    raise
                except Exception as exc:  # the worker died or the executor broke: retried below
                    lost.append((batch, exc))
        # A dying Dask worker takes the jobs queued on it along ("Lost all workers"), so each job
        # of a lost batch gets one more run, alone, one at a time; a job that kills its worker
        # again is recorded as failed.
        for batch, exc in lost:
            for s in batch:
                try:
                    outs = submit([s]).result()
                except Exception as again:  # noqa: BLE001 - recorded with its reason, never lost
                    outs = [outcome(s, "failed", reason="worker",
                                    error=f"{type(again).__name__}: {again} (first: {type(exc).__name__}: {exc})")]
                record(outs)
    except KeyboardInterrupt:
        left = (sum(len(b) for b in queue) + sum(len(b) for b in running.values()) + sum(len(b) for b, _ in lost)
                + len(deferred))
        for fut in running:
            fut.cancel()
        kill = getattr(executor, "kill", None)
        if kill is not None:
            kill()
        raise SweepInterrupted(stats, left) from None
    finally:
        bar.close()
        store.release(owner)
    return stats


class _Quiet:
    def update(self, n: int) -> None: ...
    def close(self) -> None: ...


def _progress(total: int, initial: int, label: str, enabled: bool):
    if not enabled:
        return _Quiet()
    from tqdm import tqdm
    # done/total, rate and ETA; on stderr so that the CLI's stdout stays clean
    return tqdm(total=total, initial=initial, desc=label, unit="job", file=sys.stderr,
                dynamic_ncols=True, mininterval=1.0)
