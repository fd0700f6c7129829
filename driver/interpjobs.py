"""Interpolation jobs (numpy, driver/interp.py) on the cameras of the M2 jobs.

``{"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": s, "field": p, "max_total": t}``:
Example 14 for the cameras randomCameras(2, RandomSeed => s) over ZZ/p: the minimal generators of
Sym_2(V_A) and the generators of the unlabeled rigid multiview variety beyond them, per bidegree
in (a, b) up to total degree t.  ``"model": "rigid"``: the minimal generators of J_A per
multidegree in Z^(2n) up to total degree t (the validation of the method against ``mingens``).
``"model": "table2"``: Table 2's row for n cameras up to total degree t in one process, the
same computation as the ``rm_class`` jobs below (classes of multidegrees that involve every one
of k = 2..n cameras, summed by ``table2_row``).
The cameras come from M2 (driver/m2/cameras.m2), so that every job sees the cameras of the
elimination jobs with the same seed.

Kind ``rm_class``, ``{"kind": "rm_class", "n": k, "seed": s, "field": p, "degree": [...]}``: the
minimal generators of J_A in one multidegree (a class representative, 2k entries) for the cameras
randomCameras(k, RandomSeed => s): the unit of the distributed sweeps.  ``table2_row`` sums class
results into Table 2's row for n cameras: nu_k(t) = sum over the classes of total degree t that
involve all k cameras of count x orbit, and row(t) = sum_k binomial(n, k) nu_k(t).  Here nu_k
comes from randomCameras(k, RandomSeed => s) for every k (so the jobs for k cameras serve every row
n >= k); each is one generic camera set, and generic k-subsets of n cameras behave alike.

Kind ``rm_classes``, ``{"kind": "rm_classes", "n": k, "seed": s, "field": p, "total": t}``: every
class of total degree t involving all k cameras in one process, by the leading-monomial check of
``Interpolation.leads`` (the pieces below are shared between the classes, and a class the check
settles has no generator without any elimination of it): the unit of the degree-9 sweeps (n = 5:
116 classes in about 6 minutes, 0.3 GB).  Its rows are those of ``rm_class`` plus ``certified``.
"""

from __future__ import annotations

import time
from functools import lru_cache
from math import comb
from typing import Any, Sequence

import numpy as np

from .errors import DriverError
from .interp import Interpolation, TooLarge, generator_counts
from .rigidsamples import orbit_size, rigid_sampler, support_orbits, unlabeled_sampler

MODELS = ("unlabeled", "rigid", "table2")


def cameras(n: int, seed: int, field: int) -> tuple[list[np.ndarray], str]:
    """randomCameras(n, RandomSeed => seed) over ZZ/field, and the M2 version that drew them."""
    A, version = _cameras(n, seed, field)
    return [a.copy() for a in A], version


@lru_cache(maxsize=64)
def _cameras(n: int, seed: int, field: int) -> tuple[tuple[np.ndarray, ...], str]:
    # cached per worker process: a sweep runs hundreds of class jobs on the same cameras, and
    # each M2 start costs about a second
    from .m2run import run_script
    out = run_script("cameras.m2", {"n": n, "seed": seed, "field": field}, timeout=300)
    return tuple(np.array(a, dtype=np.int64) for a in out["cameras"]), out["m2_version"]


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
        out.update(_table2(field, seed, n, top))
    else:
        J = Interpolation(rigid_sampler(A, field), (3,) * (2 * n), field, seed=seed)
        c, skip = generator_counts(J, top)
        out.update({"num_gens": sum(c.values()), "degrees": _tally(c), "by_total_degree": _by_total(c),
                    "skipped": _skipped(skip)})
    out["interp_seconds"] = round(time.monotonic() - t0, 2)
    return out


def class_count(J: Interpolation, d: Sequence[int], incremental: bool = False) -> dict[str, Any]:
    """The minimal generators of J in the multidegree d, with the sizes that produced them; a
    piece over the memory cap is reported as skipped with its size.  ``incremental``: by the
    leading-monomial check (``Interpolation.leads``); the row says whether it settled d."""
    d = tuple(d)
    row: dict[str, Any] = {"degree": _key(d), "total": sum(d), "orbit": orbit_size(d),
                           "monomials": J.monomial_count(d)}
    try:
        row["count"] = J.generators(d, incremental=incremental)
    except TooLarge as exc:
        row["skipped"] = _skipped([exc])[0]
        return row
    row.update({"dim": J.dim(d), "points": J.points_used(d)})
    if incremental:
        row["certified"] = J.certified(d)
    return row


def run_class_job(spec: dict[str, Any]) -> dict[str, Any]:
    k, seed, field, degree = spec["n"], spec["seed"], spec["field"], spec["degree"]
    if k < 2:
        raise DriverError(f"rm_class job: expected n >= 2 cameras, got {k}")
    if len(degree) != 2 * k or any(not isinstance(x, int) or isinstance(x, bool) or x < 0 for x in degree):
        raise DriverError(f"rm_class job: expected a multidegree of {2 * k} nonnegative integers for n = {k}, "
                          f"got {degree}")
    t0 = time.monotonic()
    A, version = cameras(k, seed, field)
    J = Interpolation(rigid_sampler(A, field), (3,) * (2 * k), field, seed=seed)
    out = class_count(J, degree)
    out.update({"n": k, "seed": seed, "field": field, "margin": J.margin, "m2_version": version,
                "interp_seconds": round(time.monotonic() - t0, 2)})
    return out


def run_classes_job(spec: dict[str, Any]) -> dict[str, Any]:
    """Every class of total degree ``total`` involving all k cameras in one process, by the
    leading-monomial check (``Interpolation.leads``), which shares the pieces below between
    the classes: the unit of the degree-9 sweeps."""
    k, seed, field, total = spec["n"], spec["seed"], spec["field"], spec["total"]
    if k < 2 or total < k:
        raise DriverError(f"rm_classes job: expected n >= 2 cameras and a total degree >= n (a multidegree "
                          f"involving all n cameras), got n = {k}, total = {total}")
    t0 = time.monotonic()
    A, version = cameras(k, seed, field)
    J = Interpolation(rigid_sampler(A, field), (3,) * (2 * k), field, seed=seed)
    rows = [dict(class_count(J, rep, incremental=True), n=k) for rep, _ in support_orbits(k, total)]
    return {"n": k, "seed": seed, "field": field, "total": total, "classes": rows, "margin": J.margin,
            "pieces": J.pieces(), "certified": sum(1 for r in rows if r.get("certified")),
            "m2_version": version, "interp_seconds": round(time.monotonic() - t0, 2)}


def class_specs(max_n: int, seed: int, field: int, totals: Sequence[int]) -> list[dict[str, Any]]:
    """One rm_class job per class of multidegrees involving all k cameras, k = 2..max_n."""
    return [{"kind": "rm_class", "n": k, "seed": seed, "field": field, "degree": list(rep)}
            for k in range(2, max_n + 1) for t in totals for rep, _ in support_orbits(k, t)]


def grouped_class_specs(max_n: int, seed: int, field: int, totals: Sequence[int]) -> list[dict[str, Any]]:
    """One rm_classes job per number of cameras k = 2..max_n and total degree (largest k first:
    it is the longest job)."""
    return [{"kind": "rm_classes", "n": k, "seed": seed, "field": field, "total": t}
            for k in range(max_n, 1, -1) for t in totals]


def table2_row(n: int, classes: Sequence[dict[str, Any]], totals: Sequence[int]) -> dict[str, Any]:
    """Table 2's row for n cameras from class results (rm_class results of k <= n cameras):
    generators by total degree, nu_k(t), the classes with generators, skipped pieces, and the
    largest number of cameras a generator involves (Conjecture 6: two triples, so at most 6)."""
    nu: dict[str, dict[str, int]] = {}
    found, skipped = [], []
    for c in classes:
        k = c["n"]
        if k > n or c["total"] not in totals:
            continue
        if "skipped" in c:
            skipped.append(c["skipped"])
            continue
        if c["count"]:
            cell = nu.setdefault(str(k), {})
            cell[str(c["total"])] = cell.get(str(c["total"]), 0) + c["count"] * c["orbit"]
            found.append({"cameras": k, "class": c["degree"], "count": c["count"], "orbit": c["orbit"]})
    by_total = {str(t): sum(comb(n, int(k)) * v.get(str(t), 0) for k, v in nu.items()) for t in totals}
    by_total = {t: c for t, c in by_total.items() if c}
    row = {"by_total_degree": by_total, "num_gens": sum(by_total.values()), "nu": dict(sorted(nu.items())),
           "classes": found, "skipped": skipped,
           "max_cameras_involved": max((int(k) for k in nu), default=0),
           "involving_all": sum(nu.get(str(n), {}).values()),
           "totals": list(totals)}
    if skipped:
        # pieces over the memory cap: the counts are only lower bounds, never compared as totals
        for key in ("by_total_degree", "num_gens", "involving_all"):
            row[key + "_lower_bound"] = row.pop(key)
    return row


def _table2(field: int, seed: int, n: int, top: int) -> dict[str, Any]:
    """Table 2's row for n cameras in one process (the sweeps run the classes as jobs)."""
    classes = []
    totals = list(range(2, top + 1))
    for k in range(2, n + 1):
        A, _ = cameras(k, seed, field)
        J = Interpolation(rigid_sampler(A, field), (3,) * (2 * k), field, seed=seed)
        for t in totals:
            J.forget_below(t - 1)
            classes += [dict(class_count(J, rep), n=k) for rep, _ in support_orbits(k, t)]
    return table2_row(n, classes, totals)
