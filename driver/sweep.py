"""Run a sweep: many job specs through an executor into the store, resumably.

Jobs already ``done`` in the store are skipped; the others are batched, submitted,
and each outcome is written to the store as soon as its batch returns, so a
driver killed mid-sweep loses at most the batches that were running.
"""

from __future__ import annotations

import sys
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass
from typing import Any

from .jobs import make_batches, outcome, run_batch, validate
from .provenance import code_group, code_version, current_codes
from .store import Store, spec_hash


@dataclass
class SweepStats:
    total: int = 0
    skipped: int = 0
    done: int = 0
    failed: int = 0

    def __add__(self, other: "SweepStats") -> "SweepStats":
        return SweepStats(self.total + other.total, self.skipped + other.skipped, self.done + other.done,
                          self.failed + other.failed)

    def line(self) -> str:
        return (f"{self.total} jobs: {self.skipped} already in the store, {self.done} done now, "
                f"{self.failed} failed")


def run_sweep(store: Store, sweep: str, specs: list[dict[str, Any]], executor: Executor, *,
              batch_size: int = 10, timeout: float = 3600.0, memory_mb: int | None = None,
              progress: bool = True, label: str | None = None) -> SweepStats:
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
    futures = {executor.submit(run_batch, b, timeout, memory_mb): b for b in batches}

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

    lost: list[tuple[list[dict[str, Any]], Exception]] = []
    try:
        for fut in as_completed(futures):
            try:
                record(fut.result())
            except Exception as exc:  # the worker died or the executor broke: retried below
                lost.append((futures[fut], exc))
        # A dying worker takes the jobs queued on it along (Dask: "Lost all workers"), so each job
        # of a lost batch gets one more run, alone, one at a time; a job that kills its worker again
        # (or an executor that is broken, like a local pool after a crash) is recorded as failed.
        for batch, exc in lost:
            for s in batch:
                try:
                    outs = executor.submit(run_batch, [s], timeout, memory_mb).result()
                except Exception as again:  # noqa: BLE001 - recorded with its reason, never lost
                    outs = [outcome(s, "failed", reason="worker",
                                    error=f"{type(again).__name__}: {again} (first: {type(exc).__name__}: {exc})")]
                record(outs)
    finally:
        bar.close()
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
