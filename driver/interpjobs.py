"""Interpolation jobs (numpy, driver/interp.py) on the cameras of the M2 jobs.

``{"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": s, "field": p, "max_total": t}``:
Example 14 for the cameras randomCameras(2, Seed => s) over ZZ/p: the minimal generators of
Sym_2(V_A) and the generators of the unlabeled rigid multiview variety beyond them, per bidegree
in (a, b) up to total degree t.  ``"model": "rigid"``: the minimal generators of J_A per
multidegree in Z^(2n) up to total degree t (the validation of the method against ``mingens``).
The cameras come from M2 (driver/m2/cameras.m2), so that every job sees the cameras of the
elimination jobs with the same seed.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .errors import DriverError
from .interp import Interpolation, TooLarge, generator_counts, rigid_sampler, unlabeled_sampler

MODELS = ("unlabeled", "rigid")


def cameras(n: int, seed: int, field: int) -> tuple[list[np.ndarray], str]:
    """randomCameras(n, Seed => seed) over ZZ/field, and the M2 version that drew them."""
    from .m2run import run_script
    out = run_script("cameras.m2", {"n": n, "seed": seed, "field": field}, timeout=300)
    return [np.array(a, dtype=np.int64) for a in out["cameras"]], out["m2_version"]


def _skipped(skipped: list[TooLarge]) -> list[dict[str, Any]]:
    return [{"degree": _key(e.degree), "rows": e.rows, "columns": e.cols} for e in skipped]


def _key(d: tuple[int, ...]) -> str:
    return "".join(str(x) for x in d)


def _tally(counts: dict[tuple[int, ...], int]) -> dict[str, int]:
    return {_key(d): c for d, c in sorted(counts.items(), key=lambda kv: (sum(kv[0]), kv[0]))}


def _by_total(counts: dict[tuple[int, ...], int]) -> dict[str, int]:
    out: dict[str, int] = {}
    for d, c in counts.items():
        out[str(sum(d))] = out.get(str(sum(d)), 0) + c
    return dict(sorted(out.items(), key=lambda kv: int(kv[0])))


def run_interp_job(spec: dict[str, Any]) -> dict[str, Any]:
    model, n, seed, field, top = spec["model"], spec["n"], spec["seed"], spec["field"], spec["max_total"]
    if model not in MODELS:
        raise DriverError(f"rm_interp job: unknown model {model!r}; expected one of {', '.join(MODELS)}")
    if model == "unlabeled" and n != 2:
        raise DriverError(f"rm_interp job: Example 14 (model 'unlabeled') has n = 2 cameras, got {n}")
    if n < 2 or top < 1:
        raise DriverError(f"rm_interp job: expected n >= 2 and max_total >= 1, got n = {n}, max_total = {top}")
    t0 = time.monotonic()
    A, version = cameras(n, seed, field)
    out: dict[str, Any] = {"model": model, "n": n, "seed": seed, "field": field, "max_total": top,
                           "method": "interpolation", "margin": Interpolation.margin, "m2_version": version}
    if model == "unlabeled":
        sym2 = Interpolation(unlabeled_sampler(A, field, rigid=False), (6, 6), field, seed=seed)
        rigid = Interpolation(unlabeled_sampler(A, field, rigid=True), (6, 6), field, seed=seed)
        s2, skip2 = generator_counts(sym2, top)
        new, skip = generator_counts(rigid, top, modulo=sym2)
        out.update({"sym2_gens": sum(s2.values()), "sym2_degrees": _tally(s2),
                    "new_gens": sum(new.values()), "new_degrees": _tally(new), "skipped": _skipped(skip2 + skip)})
    else:
        J = Interpolation(rigid_sampler(A, field), (3,) * (2 * n), field, seed=seed)
        c, skip = generator_counts(J, top)
        out.update({"num_gens": sum(c.values()), "degrees": _tally(c), "by_total_degree": _by_total(c),
                    "skipped": _skipped(skip)})
    out["interp_seconds"] = round(time.monotonic() - t0, 2)
    return out
