"""Distortion Varieties, its solver sweep: the f+E+lambda experiments of Section 5 (Tables 5-10,
Figures 1-2) with the numpy solver (driver/feljobs.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..paperdata import PAPER_DIR, load_table
from ..profiles import get_profile
from . import ResultOf, Spec, Sweep

#: the f+E+λ experiments (numpy jobs): per scene reading (driver.scenes.SCENE_MODELS; the first is
#: the one the cells compare), ``jobs`` jobs of ``count`` scenes per scenario, and the sideways
#: sweep (driver.felreport.SIDEWAYS_GRID) with one job of ``sweep_count`` scenes per point, and the
#: noise scenario at the pixel scales of driver.felreport.PIXEL_SCALES (``pixel_count`` scenes each)
FEL_SPECS: dict[str, dict[str, Any]] = {
    "quick": {"scenarios": ["noise-free", "noise", "sideways"], "jobs": 20, "count": 1000,
              "readings": ["random-point", "random-point-from-centre", "random-point-7", "centre"],
              "sweep_count": 5000, "pixel_count": 5000},
    "full": {"scenarios": ["noise-free", "noise", "sideways"], "jobs": 500, "count": 1000,
             "readings": ["random-point", "random-point-from-centre", "random-point-7", "centre"],
             "sweep_count": 20000, "pixel_count": 100000},
}
SWEEP_SEED = 1  # every point of the sideways sweep and of the pixel scales draws its scenes from this seed


def fel_jobs(profile: str) -> list[Spec]:
    """Every reading's scenario jobs (its name in "scene"), then the sideways sweep and the noise
    scenario at other pixel scales (scene-model parameters in "scene")."""
    from ..felreport import pixel_points, sweep_points
    cfg = FEL_SPECS[get_profile(profile).name]
    jobs = [{"kind": "fel", "scenario": sc, "seed": seed, "count": cfg["count"], "scene": reading}
            for reading in cfg["readings"] for sc in cfg["scenarios"] for seed in range(1, cfg["jobs"] + 1)]
    base = cfg["readings"][0]
    jobs += [{"kind": "fel", "scenario": "sideways", "seed": SWEEP_SEED, "count": cfg["sweep_count"],
              "scene": {"base": base, **point}} for point in sweep_points()]
    return jobs + [{"kind": "fel", "scenario": "noise", "seed": SWEEP_SEED, "count": cfg["pixel_count"],
                    "scene": {"base": base, **point}} for point in pixel_points()]


def assemble_fel(specs: list[Spec], result_of: ResultOf) -> tuple[dict[str, Any], list[int]]:
    """The fel sweep's results: per reading and scenario the summed histograms
    (``readings/<name>/<scenario>``), the default reading's (the first of the specs) also at the
    top level, where the cells of Tables 5-10 look; and one entry per point of the sideways sweep
    (``sideways_sweep``) and per pixel scale of the noise scenario (``pixel_sweep``)."""
    from ..feljobs import aggregate
    from ..scenes import DEFAULT_SCENE
    by: dict[str, dict[str, list[dict[str, Any]]]] = {}
    points: dict[str, list[dict[str, Any]]] = {}
    seeds: set[int] = set()
    default = next((s["scene"] for s in specs if isinstance(s.get("scene"), str)), None)
    for spec in specs:
        rec = result_of(spec)
        if rec is None:
            continue
        res = rec.result
        if isinstance(spec.get("scene"), dict):
            params = {k: v for k, v in spec["scene"].items() if k != "base"}
            # the sideways sweep, or the noise scenario at other pixel scales
            points.setdefault("sideways_sweep" if spec["scenario"] == "sideways" else "pixel_sweep", []).append({
                "params": params, "scene": spec["scene"], "seed": spec["seed"], "n": res["count"],
                "real_roots_counts": res["real_roots"], "positive_f_counts": res["positive_f"]})
            continue
        by.setdefault(spec.get("scene", DEFAULT_SCENE), {}).setdefault(
            spec["scenario"].replace("-", "_"), []).append(res)
        seeds.add(spec["seed"])
    readings = {name: {sc: aggregate(v) for sc, v in scs.items()} for name, scs in by.items()}
    computed: dict[str, Any] = dict(readings.get(default, {}))
    if readings:
        computed["readings"] = readings
        computed["default_reading"] = default
    computed.update(points)
    return computed, sorted(seeds)


def fel_sections(out_dir: Path, computed: dict[str, Any], prov: dict[str, Any], specs: list[Spec],
                 result_of: ResultOf) -> None:
    from ..felreport import append_fel_sections
    append_fel_sections(out_dir, computed, load_table(PAPER_DIR / "dv-solver.json", ""), prov)


FEL_SWEEP = Sweep("fel", "dv", "solver", (("dv-solver", ""),), fel_jobs, assemble_fel, "driver/feljobs.py",
                  needs_m2=False, sections=fel_sections)
