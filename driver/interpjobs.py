"""Interpolation jobs (numpy, driver/interp.py) on the cameras of the M2 jobs.

``{"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": s, "field": p, "max_total": t}``:
Example 14 for the cameras randomCameras(2, Seed => s) over ZZ/p: the minimal generators of
Sym_2(V_A) and the generators of the unlabeled rigid multiview variety beyond them, per bidegree
in (a, b) up to total degree t.  ``"model": "rigid"``: the minimal generators of J_A per
multidegree in Z^(2n) up to total degree t (the validation of the method against ``mingens``).
``"model": "table2"``: Table 2's row for n cameras up to total degree t through the classes of
multidegrees that involve every camera (``support_classes``): for k = 2..n cameras (the first k
of the n), the generators of each class representative times its orbit size give nu_k(t), the
generators of total degree t that involve exactly k given cameras, and the row is
sum_k binomial(n, k) nu_k(t) (generic cameras: every k-subset behaves like the first k).
The cameras come from M2 (driver/m2/cameras.m2), so that every job sees the cameras of the
elimination jobs with the same seed.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .errors import DriverError
from .interp import Interpolation, TooLarge, generator_counts, rigid_sampler, support_classes, unlabeled_sampler

MODELS = ("unlabeled", "rigid", "table2")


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
    elif model == "table2":
        out.update(_table2(A, field, seed, top))
    else:
        J = Interpolation(rigid_sampler(A, field), (3,) * (2 * n), field, seed=seed)
        c, skip = generator_counts(J, top)
        out.update({"num_gens": sum(c.values()), "degrees": _tally(c), "by_total_degree": _by_total(c),
                    "skipped": _skipped(skip)})
    out["interp_seconds"] = round(time.monotonic() - t0, 2)
    return out


def _table2(A: list[np.ndarray], field: int, seed: int, top: int) -> dict[str, Any]:
    from math import comb
    n = len(A)
    nu: dict[str, dict[str, int]] = {}
    classes: list[dict[str, Any]] = []
    skipped: list[TooLarge] = []
    for k in range(2, n + 1):
        J = Interpolation(rigid_sampler(A[:k], field), (3,) * (2 * k), field, seed=seed)
        nu[str(k)] = {}
        for t in range(2, top + 1):
            J.forget_below(t - 1)
            total = 0
            for rep, orbit in support_classes(k, t):
                try:
                    g = J.generators(rep)
                except TooLarge as exc:
                    skipped.append(exc)
                    continue
                total += g * orbit
                if g:
                    classes.append({"cameras": k, "class": _key(rep), "count": g, "orbit": orbit})
            if total:
                nu[str(k)][str(t)] = total
    by_total = {str(t): sum(comb(n, int(k)) * v.get(str(t), 0) for k, v in nu.items()) for t in range(2, top + 1)}
    by_total = {t: c for t, c in by_total.items() if c}
    return {"by_total_degree": by_total, "num_gens": sum(by_total.values()), "nu": nu, "classes": classes,
            "skipped": _skipped(skipped)}
