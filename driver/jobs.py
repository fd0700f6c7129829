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
    """One job kind: its required fields, and either an M2 script (with how a batch maps to one
    M2 spec and back) or a Python function (a numpy job, run in the worker itself)."""
    name: str
    required: dict[str, type | tuple[type, ...]]
    script: str | None = None
    to_m2: Callable[[list[dict[str, Any]]], dict[str, Any]] | None = None
    split: Callable[[dict[str, Any], list[dict[str, Any]]], list[Any]] | None = None
    batchable: bool = True
    python: Callable[[dict[str, Any]], Any] | None = None


#: rigidMultiviewIdeal's strategies, for an rm spec's options["strategy"] (checked here so that a typo fails
#: before M2 starts; tests/test_reproduce_rm.py keeps it equal to rigidStrategies in RigidMultiview/rigid.m2)
RM_STRATEGIES = ("TwoStage", "Triples", "Sparse", "Eliminate")


def _rm_to_m2(specs: list[dict[str, Any]]) -> dict[str, Any]:
    first = specs[0]
    opts = dict(first.get("options", {}))
    seeds = [s["seed"] for s in specs]
    m2 = {"field": first["field"], "seeds": {str(first["n"]): seeds}}
    for key, value in opts.items():
        m2[key] = seeds if key == "remark5_ugb" and value is True else value
    return m2


def _rm_split(out: dict[str, Any], specs: list[dict[str, Any]]) -> list[Any]:
    rows = out[f"n{specs[0]['n']}"]
    return [rows[str(s["seed"])] for s in specs]


def _section4_to_m2(specs: list[dict[str, Any]]) -> dict[str, Any]:
    s = specs[0]
    return {"field": s["field"], "seeds": {}, "section4": s["parts"], "section4_seed": s["seed"]}


def _dv_to_m2(specs: list[dict[str, Any]]) -> dict[str, Any]:
    s = specs[0]
    return {"seeds": s["seeds"], "eliminate": s["eliminate"], "tables": s["tables"]}


def _probe_to_m2(specs: list[dict[str, Any]]) -> dict[str, Any]:
    return {"jobs": [{k: v for k, v in s.items() if k != "kind"} for s in specs]}


def _sections_to_m2(specs: list[dict[str, Any]]) -> dict[str, Any]:
    first = specs[0]
    return {"descriptor": first["descriptor"], "field": first["field"], "seeds": [s["seed"] for s in specs]}


def _sections_split(out: dict[str, Any], specs: list[dict[str, Any]]) -> list[Any]:
    return [out["sections"][str(s["seed"])] for s in specs]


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


KINDS: dict[str, Kind] = {k.name: k for k in [
    Kind("rm", {"n": int, "seed": int, "field": int}, "rm_tables.m2", _rm_to_m2, _rm_split),
    Kind("rm_section4", {"seed": int, "field": int, "parts": list}, "rm_tables.m2", _section4_to_m2,
         lambda out, specs: [out["section4"]], batchable=False),
    Kind("dv", {"seeds": list, "eliminate": bool, "tables": list}, "dv_tables.m2", _dv_to_m2,
         lambda out, specs: [out], batchable=False),
    Kind("dv_section", {"descriptor": str, "seed": int, "field": int}, "dv_sections.m2", _sections_to_m2,
         _sections_split, batchable=False),
    Kind("dv_tropical", {"model": str, "symmetry": bool, "seed": int}, "dv_tropical.m2", lambda specs: specs[0],
         lambda out, specs: [out], batchable=False),
    Kind("dv_tropical_degree", {"descriptor": str, "seed": int}, "dv_tropical.m2", lambda specs: specs[0],
         lambda out, specs: [out], batchable=False),
    Kind("dv_theorem44", {"seed": int}, "dv_tropical.m2", lambda specs: specs[0],
         lambda out, specs: [out], batchable=False),
    Kind("probe", {"behaviour": str}, "probe.m2", _probe_to_m2, lambda out, specs: out["results"]),
    Kind("fel", {"scenario": str, "seed": int, "count": int}, batchable=False, python=_fel),
    Kind("rm_interp", {"model": str, "n": int, "seed": int, "field": int, "max_total": int}, batchable=False,
         python=_interp),
    Kind("rm_class", {"n": int, "seed": int, "field": int, "degree": list}, batchable=False, python=_class),
    Kind("rm_classes", {"n": int, "seed": int, "field": int, "total": int}, batchable=False, python=_classes),
]}


def validate(spec: Any) -> dict[str, Any]:
    """Check that ``spec`` is a well-formed job spec; return it, or raise DriverError naming the problem."""
    if not isinstance(spec, dict):
        raise DriverError(f"malformed spec: expected a JSON object, got {spec!r}")
    kind = spec.get("kind")
    if kind not in KINDS:
        raise DriverError(f"malformed spec: unknown kind {kind!r}; expected one of {', '.join(sorted(KINDS))}")
    for field, typ in KINDS[kind].required.items():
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
    if not KINDS[spec["kind"]].batchable:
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


def _probe_worker_death(specs: list[dict[str, Any]]) -> None:
    """Test support: a probe with behaviour "die" ends the worker process itself (as a crash
    or an OOM kill of the worker would); with a "marker" path it does so only the first time."""
    import os
    for s in specs:
        if s["behaviour"] == "die":
            marker = s.get("marker")
            if marker is None or not os.path.exists(marker):
                if marker is not None:
                    open(marker, "w").close()
                os._exit(17)


def run_batch(specs: list[dict[str, Any]], timeout: float = 3600.0,
              memory_mb: int | None = None) -> list[dict[str, Any]]:
    """Run specs of one kind (one batch) and return one outcome per spec, in order.

    Never raises for a failing computation: an M2 error, crash, timeout, memory
    exhaustion or missing / invalid JSON becomes a ``failed`` (or ``timeout``)
    outcome with the reason.  This is the function executors run on workers.
    """
    for s in specs:
        validate(s)
    kind = KINDS[specs[0]["kind"]]
    if any(s["kind"] != kind.name for s in specs):
        raise DriverError("run_batch: a batch must hold one kind of job")
    if kind.name == "probe":
        _probe_worker_death(specs)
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
        out = run_script(kind.script, kind.to_m2(specs), timeout=timeout * len(specs), memory_mb=memory_mb)
        results = kind.split(out, specs)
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
