"""Job kinds: what a spec means, and how a batch of specs of one kind runs.

A spec is plain JSON data, e.g. ``{"kind": "rm", "n": 3, "seed": 17, "field": 32003}``.
Specs of one kind that differ only in their seed are batched into one M2 process
(start-up and package loading cost seconds; many small computations share them).
If a batch fails, its jobs are rerun one by one, so that the failure is pinned on
the job that caused it and the others still succeed.

Only the kinds in :data:`KINDS` run; a worker (local or Dask) never executes
anything else.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

from .errors import DriverError, M2Failure
from .m2run import check_spec, run_script


@dataclass(frozen=True)
class Kind:
    """One job kind: its required fields, and either an M2 job script (driver/m2/, the protocol of
    driver/m2/jobs.m2: the specs of a batch in, one result per spec out) or a Python function (a
    numpy job, run in the worker itself)."""
    name: str
    required: dict[str, type | tuple[type, ...]]
    script: str | None = None
    batchable: bool = True
    python: Callable[[dict[str, Any]], Any] | None = None
    before_batch: Callable[[list[dict[str, Any]]], None] | None = None  # runs in the worker first


#: rigidMultiviewIdeal's strategies, for an rm spec's options["strategy"] (checked here so that a typo fails
#: before M2 starts; tests/test_reproduce_rm.py keeps it equal to rigidStrategies in RigidMultiview/rigid.m2)
RM_STRATEGIES = ("TwoStage", "Triples", "Sparse", "Eliminate")


def _fel(spec: dict[str, Any]) -> Any:
    from .feljobs import run_fel_job
    return run_fel_job(spec)


def _interp(spec: dict[str, Any]) -> Any:
    from .interpjobs import run_interp_job
    return run_interp_job(spec)


def _class(spec: dict[str, Any]) -> Any:
    from .interpjobs import run_class_job
    return run_class_job(spec)


def _classes(spec: dict[str, Any]) -> Any:
    from .interpjobs import run_classes_job
    return run_classes_job(spec)


#: the kinds of the papers' sweeps; batchable kinds share one M2 process per batch (same spec but
#: for the seed)
KINDS: dict[str, Kind] = {k.name: k for k in [
    Kind("rm", {"n": int, "seed": int, "field": int}, "rm_jobs.m2"),
    Kind("rm_section4", {"seed": int, "field": int, "parts": list}, "rm_jobs.m2", batchable=False),
    Kind("dv", {"seeds": list, "eliminate": bool, "tables": list}, "dv_jobs.m2", batchable=False),
    Kind("dv_section", {"descriptor": str, "seed": int, "field": int}, "dv_jobs.m2"),
    Kind("dv_tropical", {"model": str, "symmetry": bool, "seed": int}, "dv_jobs.m2", batchable=False),
    Kind("dv_tropical_degree", {"descriptor": str, "seed": int}, "dv_jobs.m2", batchable=False),
    Kind("dv_theorem44", {"seed": int}, "dv_jobs.m2", batchable=False),
    Kind("fel", {"scenario": str, "seed": int, "count": int}, batchable=False, python=_fel),
    Kind("rm_interp", {"model": str, "n": int, "seed": int, "field": int, "max_total": int}, batchable=False,
         python=_interp),
    Kind("rm_class", {"n": int, "seed": int, "field": int, "degree": list}, batchable=False, python=_class),
    Kind("rm_classes", {"n": int, "seed": int, "field": int, "total": int}, batchable=False, python=_classes),
]}

#: set to "1" to make the test kinds of driver.testing runnable (tests and `make bench` do; the
#: variable reaches worker processes, local or Dask, through their environment)
TEST_KINDS_VARIABLE = "AVDRIVER_TEST_KINDS"


def kinds() -> dict[str, Kind]:
    """The kinds that run here: :data:`KINDS`, and the test kinds when TEST_KINDS_VARIABLE is set."""
    import os
    if os.environ.get(TEST_KINDS_VARIABLE) == "1":
        from .testing import TEST_KINDS
        return {**KINDS, **TEST_KINDS}
    return KINDS


def validate(spec: Any) -> dict[str, Any]:
    """Check that ``spec`` is a well-formed job spec; return it, or raise DriverError naming the problem."""
    if not isinstance(spec, dict):
        raise DriverError(f"malformed spec: expected a JSON object, got {spec!r}")
    kind = spec.get("kind")
    known = kinds()
    if kind not in known:
        raise DriverError(f"malformed spec: unknown kind {kind!r}; expected one of {', '.join(sorted(known))}")
    for field, typ in known[kind].required.items():
        if field not in spec:
            raise DriverError(f"malformed spec: kind {kind!r} needs field {field!r}: {spec}")
        if not isinstance(spec[field], typ) or isinstance(spec[field], bool) and typ is int:
            raise DriverError(f"malformed spec: field {field!r} of kind {kind!r} must be {typ.__name__}, "
                              f"got {spec[field]!r}")
    strategy = spec.get("options", {}).get("strategy") if kind == "rm" and isinstance(spec.get("options"), dict) else None
    if strategy is not None and strategy not in RM_STRATEGIES:
        raise DriverError(f"malformed spec: unknown strategy {strategy!r} for kind 'rm'; expected one of "
                          f"{', '.join(RM_STRATEGIES)} (rigidMultiviewIdeal's Strategy)")
    if "timeout" in spec and (isinstance(spec["timeout"], bool) or not isinstance(spec["timeout"], (int, float))
                              or not spec["timeout"] > 0):
        raise DriverError(f"malformed spec: field 'timeout' must be a positive number of seconds, "
                          f"got {spec['timeout']!r}")
    if kind == "fel":  # its scene model and options, before a worker gets it
        from .feljobs import check_fel_spec
        check_fel_spec(spec)
    check_spec(spec)
    return spec


def batch_key(spec: dict[str, Any]) -> str:
    """Specs with the same key may share one M2 process: everything but the seed agrees."""
    from .store import canonical
    if not kinds()[spec["kind"]].batchable:
        return canonical(spec)
    return canonical({k: v for k, v in spec.items() if k != "seed"})


def make_batches(specs: list[dict[str, Any]], size: int) -> list[list[dict[str, Any]]]:
    groups: dict[str, list[dict[str, Any]]] = {}
    for s in specs:
        groups.setdefault(batch_key(s), []).append(s)
    return [g[i:i + max(1, size)] for g in groups.values() for i in range(0, len(g), max(1, size))]


def outcome(spec: dict[str, Any], status: str, *, result: Any = None, reason: str | None = None,
            error: str | None = None, seconds: float | None = None, m2_version: str | None = None) -> dict[str, Any]:
    return {"spec": spec, "status": status, "result": result, "reason": reason, "error": error,
            "seconds": seconds, "m2_version": m2_version}


def run_batch(specs: list[dict[str, Any]], timeout: float = 3600.0,
              memory_mb: int | None = None) -> list[dict[str, Any]]:
    """Run specs of one kind (one batch) and return one outcome per spec, in order.

    Never raises for a failing computation: an M2 error, crash, timeout, memory
    exhaustion or missing / invalid JSON becomes a ``failed`` (or ``timeout``)
    outcome with the reason.  This is the function executors run on workers.
    """
    for s in specs:
        validate(s)
    kind = kinds()[specs[0]["kind"]]
    if any(s["kind"] != kind.name for s in specs):
        raise DriverError("run_batch: a batch must hold one kind of job")
    if kind.before_batch is not None:
        kind.before_batch(specs)
    if kind.python is not None:  # numpy jobs: no M2; an exception is the job's failure
        outs = []
        for s in specs:
            t0 = time.monotonic()
            try:
                outs.append(outcome(s, "done", result=kind.python(s), seconds=time.monotonic() - t0))
            except Exception as exc:  # noqa: BLE001 - recorded with its reason, never raised
                outs.append(outcome(s, "failed", reason="error", error=f"{type(exc).__name__}: {exc}",
                                    seconds=time.monotonic() - t0))
        return outs
    # a spec's own "timeout" (seconds) raises the limit for its job: the long ones of a profile
    # (n = 5 rigid multiview ideals) carry it, so the command line's default need not change
    timeout = max([timeout] + [float(s.get("timeout", 0)) for s in specs])
    t0 = time.monotonic()
    try:
        out = run_script(kind.script, {"jobs": specs}, timeout=timeout * len(specs), memory_mb=memory_mb)
        results = out["results"]
        if not isinstance(results, list) or len(results) != len(specs):
            raise KeyError(f"results: expected a list of {len(specs)} results")
    except M2Failure as exc:
        if len(specs) > 1:  # pin the failure on its job; the others still count
            return [o for s in specs for o in run_batch([s], timeout, memory_mb)]
        status = "timeout" if exc.reason == "timeout" else "failed"
        return [outcome(specs[0], status, reason=exc.reason, error=str(exc), seconds=time.monotonic() - t0)]
    except (KeyError, IndexError, TypeError) as exc:
        if len(specs) > 1:
            return [o for s in specs for o in run_batch([s], timeout, memory_mb)]
        return [outcome(specs[0], "failed", reason="bad-result",
                        error=f"{kind.script} returned a result without the expected fields: {exc!r}",
                        seconds=time.monotonic() - t0)]
    per_job = (time.monotonic() - t0) / len(specs)
    version = out.get("m2_version")
    return [outcome(s, "done", result=r, seconds=per_job, m2_version=version) for s, r in zip(specs, results)]
