"""Numpy jobs: the f+E+λ solver on batches of random scenes (Section 5.2's experiments).

A job ``{"kind": "fel", "scenario": "noise-free", "seed": s, "count": n}`` solves n scenes drawn
from seed s and returns histograms: the number of real solutions on G''_[v] (Tables 5, 7, 9)
and of positive real focal lengths from (27) (Tables 6, 8, 10), with the accuracy of the root
closest to the ground truth.  Scenarios: "noise-free" (Tables 5, 6), "noise" (σ = 2 px,
Tables 7, 8) and "sideways" (close-to-sideways motion, noise-free, Tables 9, 10).  An optional
``"scene"`` chooses the scene model (driver.scenes.scene_model: a name such as "random-point", the
default, or "centre", or a dict of parameters); the result records it in full (``scene_model``,
with its name in ``scene_name``).  An optional
``"backend"`` ("auto", "c" or "numpy", see driver.minimal.BACKENDS) chooses the solver's code;
the result records the one that ran (``backend``), and the aggregate the set of them.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from .errors import DriverError
from .histograms import counts, log10_bins

SCENARIOS = ("noise-free", "noise", "sideways")


#: the fields a fel spec may have besides the required scenario, seed and count
OPTIONAL_FIELDS = ("kind", "scene", "backend", "timeout")


def check_fel_spec(spec: dict[str, Any]):
    """The scene model of a fel spec, after checking its fields; DriverError naming the problem."""
    from .minimal import BACKENDS
    from .scenes import SceneModelError, scene_model
    extra = sorted(set(spec) - set(OPTIONAL_FIELDS) - {"scenario", "seed", "count"})
    if extra:
        raise DriverError(f"fel job: unknown field(s) {', '.join(extra)}; a fel spec has scenario, seed, count "
                          f"and optionally {', '.join(OPTIONAL_FIELDS[1:])}")
    if spec.get("backend", "auto") not in BACKENDS:
        raise DriverError(f"fel job: unknown backend {spec['backend']!r}; expected one of {', '.join(BACKENDS)}")
    if spec["scenario"] not in SCENARIOS:
        raise DriverError(f"fel job: unknown or not yet implemented scenario {spec['scenario']!r}; "
                          f"expected one of {', '.join(SCENARIOS)}")
    if spec["count"] < 1:
        raise DriverError(f"fel job: count must be positive, got {spec['count']}")
    try:
        return scene_model(spec.get("scene"))
    except SceneModelError as exc:
        raise DriverError(f"fel job: {exc}") from None


def run_fel_job(spec: dict[str, Any]) -> dict[str, Any]:
    from .minimal import solve_batch
    from .scenes import noisy_scenes, paper_scenes
    scene_name, model = check_fel_spec(spec)
    scenario, seed, count = spec["scenario"], spec["seed"], spec["count"]
    backend = spec.get("backend", "auto")
    if scenario == "noise":
        xf, xd, truth = noisy_scenes(count, seed, model=model)
    else:
        xf, xd, truth = paper_scenes(count, seed, "sideways" if scenario == "sideways" else "general", model)
    out = solve_batch(xf, xd, backend=backend, as_arrays=True)
    lam_s, f_s = out["lam"], out["f"]                 # (count, 23): real solutions, NaN elsewhere
    real = np.sum(np.isfinite(lam_s), axis=1)
    pos = np.sum(np.isfinite(f_s), axis=1)
    with np.errstate(invalid="ignore"):   # the closest real solution to the truth; inf if none
        lam_err = np.min(np.where(np.isfinite(lam_s), np.abs(lam_s - truth["lam"][:, None])
                                  / np.maximum(np.abs(truth["lam"]), 1e-300)[:, None], np.inf), axis=1)
        f_err = np.min(np.where(np.isfinite(f_s), np.abs(f_s - truth["f"][:, None]) / truth["f"][:, None], np.inf),
                       axis=1)

    return {"scenario": scenario, "seed": seed, "count": count, "backend": out["backend"],
            "scene_name": scene_name, "scene_model": model.as_dict(),
            "real_roots": counts(real), "positive_f": counts(pos),
            "failed": int(np.sum(out["failed"])), "unstable": int(np.sum(out["unstable"])),
            "no_close_root": int(np.sum(lam_err > 1e-6)),
            "log10_err_lam": log10_bins(lam_err, 2), "log10_err_f": log10_bins(f_err, 2)}  # bins of Figure 1


def aggregate(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Sum the histograms of many jobs of one scenario; percentages per count."""
    n = sum(r["count"] for r in results)
    out: dict[str, Any] = {"n": n, "jobs": len(results)}
    for key in ("real_roots", "positive_f", "log10_err_lam", "log10_err_f"):
        total: dict[str, int] = {}
        for r in results:
            for k, c in r[key].items():
                total[k] = total.get(k, 0) + c
        if key in ("real_roots", "positive_f"):  # every possible count, observed or not
            total = {str(k): total.get(str(k), 0) for k in range(24)}
            out[key] = {k: 100.0 * c / n for k, c in total.items()}
        out[key + "_counts"] = total
    out["failed"] = sum(r["failed"] for r in results)
    out["no_close_root"] = sum(r["no_close_root"] for r in results)
    out["unstable"] = sum(r.get("unstable", 0) for r in results)
    out["backends"] = sorted({r.get("backend", "numpy") for r in results})  # results before the C kernel: numpy
    models = {json.dumps(r["scene_model"], sort_keys=True) for r in results if "scene_model" in r}
    if len(models) == 1:
        out["scene_model"] = json.loads(models.pop())
    elif models:
        raise DriverError("fel aggregate: the jobs of one histogram used different scene models")
    return out
