"""`avdriver reproduce`: recompute the papers' tables and write tables/reproduced/."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import REPO_ROOT
from .errors import DriverError
from .executors import make_executor
from .interp import multidegrees, support_classes
from .interpjobs import class_specs, grouped_class_specs, table2_row
from .m2run import gfan_executable, m2_executable
from .paperdata import PAPER_DIR, load_notes, load_table
from .provenance import code_group, code_version, current_codes, provenance
from .report import BAD, MISSING, OK, compare, insert_section, write_table_report
from .selection import select_jobs
from .store import Store, canonical
from .sweep import SweepStats, restamp_current, run_sweep


@dataclass(frozen=True)
class Profile:
    name: str
    seeds: tuple[int, ...]
    eliminate: bool
    description: str


PROFILES: dict[str, Profile] = {
    "quick": Profile("quick", (1, 2), True,
                     "every table row once (deterministic), random examples for 2 seeds; minutes on 2 cores"),
    "full": Profile("full", tuple(range(1, 11)), True,
                    "every table row once, random examples for 10 seeds"),
}

#: paper -> (M2 script, [(paper file stem, computed prefix)])
PAPERS: dict[str, tuple[str, list[tuple[str, str]]]] = {
    "dv": ("dv_tables.m2", [("dv-table1", "table1"), ("dv-table2", "table2"),
                            ("dv-table3", "table3"), ("dv-table4", "table4"), ("dv-examples", "examples")]),
    "rm": ("rm_tables.m2", [("rm-results", ""), ("rm-table2", "")]),
    "fel": ("", [("dv-solver", "")]),
}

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

#: per paper and profile: the M2 spec
RM_SPECS: dict[str, dict[str, Any]] = {
    "quick": {"field": 32003, "seeds": {"2": [1, 2, 3, 4, 5], "3": [1], "4": [1]}, "betti3": True,
              "theorem7": True, "corollary9": True, "remark5_ugb": [1], "example14_seeds": [1, 2],
              "example14_interp": {"max_total": 5, "seeds": [1]},
              "table2_classes": {"max_n": 7, "seeds": [1], "totals": list(range(2, 9))},
              "interp_multidegrees": {"n": [2, 3], "seeds": [1], "max_total": 8},
              "section4": ["example14", "corollary13_world", "corollary13", "proposition12"]},
    "full": {"field": 32003, "seeds": {"2": list(range(1, 1001)), "3": list(range(1, 101)),
                                       "4": list(range(1, 101)), "5": [1, 2, 3]}, "betti3": True,
             # n = 5 by rigidMultiviewIdeal's Strategy "Triples" (certified; 22 minutes of CPU and
             # 9.6 GB for seed 1, so at most two such jobs fit in this machine's 23 GB at once;
             # "TwoStage" did not finish in 30 minutes), with a wall-clock limit of its own
             "strategy": {"5": "Triples"}, "timeout": {"5": 4 * 3600},
             "theorem7": True, "corollary9": True, "remark5_ugb": list(range(1, 21)),
             "example14_seeds": list(range(1, 51)),
             "example14_interp": {"max_total": 6, "seeds": list(range(1, 51))},
             "table2_classes": {"max_n": 7, "seeds": [1, 2, 3], "totals": list(range(2, 9))},
             "degree9_classes": {"max_n": 6, "seeds": [1]},
             "interp_multidegrees": {"n": [2, 3], "seeds": [1], "max_total": 8},
             "section4": ["example14", "corollary13_world", "corollary13", "proposition12"]},
}


def seed_ranges(seeds: Any) -> str:
    """Seeds as runs: [1, 2, 3, 5, 7, 8] -> "1-3, 5, 7-8" (anything else as given)."""
    if not isinstance(seeds, list) or not all(isinstance(x, int) for x in seeds):
        return str(seeds)
    runs: list[list[int]] = []
    for x in sorted(set(seeds)):
        if runs and x == runs[-1][1] + 1:
            runs[-1][1] = x
        else:
            runs.append([x, x])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in runs)


def get_profile(name: str) -> Profile:
    if name not in PROFILES:
        raise DriverError(f"unknown profile {name!r}; expected one of {', '.join(PROFILES)}")
    return PROFILES[name]


def get_paper(name: str) -> tuple[str, list[tuple[str, str]]]:
    if name not in PAPERS:
        raise DriverError(f"unknown paper {name!r}; expected one of {', '.join(PAPERS)}")
    return PAPERS[name]


DEFAULT_STORE = REPO_ROOT / "results" / "store.sqlite"


def sweep_name(paper: str, profile: str) -> str:
    return f"{paper}-{profile}"


def rm_jobs(profile: str) -> list[dict[str, Any]]:
    """The RM sweep: one job per (number of cameras, seed), and one for Section 4."""
    cfg = RM_SPECS[get_profile(profile).name]
    field = cfg["field"]
    specs: list[dict[str, Any]] = []
    for nk, seeds in cfg["seeds"].items():
        n = int(nk)
        for seed in seeds:
            opts: dict[str, Any] = {}
            if n == 2 and seed in cfg.get("remark5_ugb", []):
                opts["remark5_ugb"] = True
            if n == 3:
                opts.update({k: True for k in ("betti3", "theorem7", "corollary9") if cfg.get(k)})
            if nk in cfg.get("strategy", {}):
                opts["strategy"] = cfg["strategy"][nk]
            spec: dict[str, Any] = {"kind": "rm", "n": n, "seed": seed, "field": field}
            if nk in cfg.get("timeout", {}):
                spec["timeout"] = cfg["timeout"][nk]
            if opts:
                spec["options"] = opts
            specs.append(spec)
    # Section 4: the parts for seed 1, and Example 14 and Proposition 12 again for
    # "example14_seeds" (the paper: Example 14 with 50 camera choices)
    if cfg.get("section4"):
        specs.append({"kind": "rm_section4", "seed": 1, "field": field, "parts": list(cfg["section4"])})
    e14 = [p for p in cfg.get("section4", []) if p in ("example14", "proposition12")]
    for seed in cfg.get("example14_seeds", []):
        if seed != 1 and e14:
            specs.append({"kind": "rm_section4", "seed": seed, "field": field, "parts": e14})
    # Example 14's unlabeled rigid multiview variety by interpolation (driver/interp.py): its
    # elimination had not finished after 15 minutes
    e14i = cfg.get("example14_interp")
    if e14i:
        for seed in e14i["seeds"]:
            specs.append({"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": seed, "field": field,
                          "max_total": e14i["max_total"]})
    # the validation per multidegree: every multidegree of total degree <= 8 for n = 2 and 3 by
    # interpolation (model "rigid"), against the eliminated ideal of the same cameras
    mv = cfg.get("interp_multidegrees")
    if mv:
        specs += [{"kind": "rm_interp", "model": "rigid", "n": n, "seed": seed, "field": field,
                   "max_total": mv["max_total"]} for n in mv["n"] for seed in mv["seeds"]]
    # Table 2 and Conjecture 6 by interpolation (no elimination; driver/interpjobs.py): one job per
    # class of multidegrees involving all k cameras, k = 2..max_n, total degree <= 8
    t2 = cfg.get("table2_classes")
    if t2:
        for seed in t2["seeds"]:
            specs += class_specs(t2["max_n"], seed, field, t2["totals"])
    # degree 9: one job per number of cameras (rm_classes), which shares the pieces below
    # between the classes (Interpolation.leads)
    d9 = cfg.get("degree9_classes")
    if d9:
        for seed in d9["seeds"]:
            specs += grouped_class_specs(d9["max_n"], seed, field, [9])
    return specs


def _class_rows(spec: dict[str, Any], res: Any) -> tuple[int, list[dict[str, Any]] | None]:
    """The total degree of a class job (rm_class or rm_classes) and its class rows (None: no result)."""
    if spec["kind"] == "rm_class":
        return sum(spec["degree"]), None if res is None else [res]
    return spec["total"], None if res is None else res["classes"]


def assemble_classes(by_seed: dict[int, list[tuple[dict[str, Any], Any]]]) -> dict[str, Any]:
    """Table 2's rows (total degree <= 8) and the degree-9 check from the rm_class and rm_classes
    jobs, per seed: a row for n cameras only when every class job of k <= n cameras for that seed
    has a result (rec is None otherwise)."""
    out: dict[str, Any] = {}
    for seed, jobs in by_seed.items():
        for label, totals in (("", list(range(2, 9))), ("_degree9", [9])):
            mine = [(spec, res) for spec, res in jobs if _class_rows(spec, res)[0] in totals]
            for n in range(2, max((spec["n"] for spec, _ in mine), default=1) + 1):
                part = [(spec, res) for spec, res in mine if spec["n"] <= n]
                if any(res is None for _, res in part):
                    continue
                rows = [r for spec, res in part for r in _class_rows(spec, res)[1] or []]
                row = table2_row(n, rows, totals)
                row["jobs"] = len(part)
                row["interp_seconds"] = round(sum(res["interp_seconds"] for _, res in part), 1)
                if any(spec["kind"] == "rm_classes" for spec, _ in part):
                    row["certified"] = sum(1 for r in rows if r.get("certified"))
                out.setdefault(f"n{n}{label}", {})[str(seed)] = row
    return out


#: deg X_[u] by random linear sections (kind dv_section, one job per row and seed): the rows of
#: Tables 1-3 left out per profile (quick: Table 3's three largest, minutes per section each)
DV_SECTIONS: dict[str, dict[str, Any]] = {
    "quick": {"field": 32003, "skip": ["lambda1mu1+E+lambda2mu2", "lambda1mu1f+E+flambda2mu2",
                                       "lambda1mu1+E+flambda2mu2"]},
    "full": {"field": 32003, "skip": []},
}


def dv_row_tables() -> dict[str, str]:
    """Each row of Tables 1-3 (its descriptor) and the computed prefix of its table."""
    _, tables = PAPERS["dv"]
    return {row["key"]: prefix for stem, prefix in tables if prefix in ("table1", "table2", "table3")
            for row in load_table(PAPER_DIR / f"{stem}.json", prefix).rows}


#: Table 4: the tropical varieties of the four two-view models (kind dv_tropical, gfan), each
#: traversed with the model's coordinate symmetries from a starting cone of its parametrization
DV_TROPICAL_MODELS = ["F", "E", "G", "G'"]
#: deg X_[u] by the method after Theorem 4.4 (kind dv_tropical_degree): the rows of F per profile
#: (Table 3's takes about 8 minutes of vertex enumeration, so only the full profile has it), and
#: rows of G' (our G', the paper's G of Table 4): E+flambda (4 minutes) in both profiles, the
#: other two (13 and 16 minutes) in the full profile; G's f+E+flambda (1380 cones, 13 minutes,
#: full); G''s f+E+lambda (the minimal problem of Section 5, 4 minutes, both).  E's rows are
#: left out: trop(E) has 6498 maximal cones, about an hour of vertex enumeration per row
DV_TROPICAL_DEGREES: dict[str, list[str]] = {
    "quick": ["F+lambda", "lambda+F+lambda", "lambda1+F+lambda2", "E+flambda", "f+E+lambda"],
    "full": ["F+lambda", "lambda+F+lambda", "lambda1+F+lambda2", "lambda1mu1+F+lambda2mu2",
             "E+flambda", "lambda+E+flambda", "lambda1+E+flambda2", "f+E+flambda", "f+E+lambda"],
}


def dv_jobs(profile: str) -> list[dict[str, Any]]:
    """The DV sweep: one job for the tables and examples, and one dv_section job per row of
    Tables 1-3 and seed (the degree counted on a random linear space)."""
    prof = get_profile(profile)
    _, tables = PAPERS["dv"]
    cfg = DV_SECTIONS[prof.name]
    return ([{"kind": "dv", "seeds": list(prof.seeds), "eliminate": prof.eliminate,
              "tables": [prefix for _, prefix in tables]}]
            + [{"kind": "dv_section", "descriptor": desc, "seed": seed, "field": cfg["field"]}
               for desc in dv_row_tables() if desc not in cfg["skip"] for seed in prof.seeds]
            + [{"kind": "dv_tropical", "model": m, "symmetry": True, "seed": 0} for m in DV_TROPICAL_MODELS]
            + [{"kind": "dv_tropical_degree", "descriptor": d, "seed": 0} for d in DV_TROPICAL_DEGREES[prof.name]]
            + [{"kind": "dv_theorem44", "seed": 0}])


#: the fans of Table 4 (rays, lineality space, maximal cones, multiplicities) as computed by the
#: dv_tropical jobs, kept in tables/reproduced/ so that `make test` checks them without gfan's
#: traversal (tests/test_tropical_cache.py); `make reproduce-tables` rewrites the file
TROPICAL_FANS = "dv-tropical-fans.json"
FAN_KEYS = ("dim", "lineality", "f_vector", "multiplicities", "symmetries", "rays", "lineality_space",
            "maximal_cones", "cone_multiplicities", "m2_version", "gfan_version", "seconds")


def write_tropical_fans(path: Path, specs: list[dict[str, Any]], store: Store, prov: dict[str, Any]) -> None:
    """The fans of the dv_tropical jobs with a result of the current code, each with the job that
    recomputes it; models without one keep their earlier entry only if the file has it (it is
    never dropped silently: the entry says which code computed it)."""
    codes, code = current_codes()["dv"], code_version("dv")
    old = json.loads(path.read_text())["fans"] if path.exists() else {}
    fans: dict[str, Any] = {}
    for spec in specs:
        if spec["kind"] != "dv_tropical":
            continue
        rec = store.get(spec)
        if rec is not None and rec.status == "done" and rec.code in codes:
            fans[spec["model"]] = {**{k: rec.result[k] for k in FAN_KEYS if k in rec.result},
                                   "code_version": code, "seed": spec["seed"],
                                   "recompute": f"python3 -m driver job '{canonical(spec)}'"}
        elif spec["model"] in old:
            fans[spec["model"]] = old[spec["model"]]
    if fans:
        path.write_text(json.dumps({"provenance": prov, "fans": fans}, sort_keys=True, separators=(",", ":")))


def fel_jobs(profile: str) -> list[dict[str, Any]]:
    """Every reading's scenario jobs (its name in "scene"), then the sideways sweep and the noise
    scenario at other pixel scales (scene-model parameters in "scene")."""
    from .felreport import pixel_points, sweep_points
    cfg = FEL_SPECS[get_profile(profile).name]
    jobs = [{"kind": "fel", "scenario": sc, "seed": seed, "count": cfg["count"], "scene": reading}
            for reading in cfg["readings"] for sc in cfg["scenarios"] for seed in range(1, cfg["jobs"] + 1)]
    base = cfg["readings"][0]
    jobs += [{"kind": "fel", "scenario": "sideways", "seed": SWEEP_SEED, "count": cfg["sweep_count"],
              "scene": {"base": base, **point}} for point in sweep_points()]
    return jobs + [{"kind": "fel", "scenario": "noise", "seed": SWEEP_SEED, "count": cfg["pixel_count"],
                    "scene": {"base": base, **point}} for point in pixel_points()]


def paper_jobs(paper: str, profile: str, only: tuple[str, ...] = ()) -> list[dict[str, Any]]:
    """The jobs of a paper's sweep, restricted by ``only`` (see :func:`select_jobs`)."""
    get_paper(paper)
    specs = {"rm": rm_jobs, "dv": dv_jobs, "fel": fel_jobs}[paper](profile)
    return select_jobs(specs, only, sweep_name(paper, profile))


def assemble(paper: str, specs: list[dict[str, Any]], store: Store) -> tuple[dict[str, Any], list[int]]:
    """The computed results of a sweep, from the store, in the layout the paper tables refer to.
    Jobs without a result of the current code are left out (their cells read "not computed")."""
    # only results of the code in this checkout count: of the files the job's kind depends on
    codes = current_codes()

    def current(rec: Any, spec: dict[str, Any]) -> bool:
        return rec is not None and rec.status == "done" and rec.code in codes[code_group(spec["kind"])]
    if paper == "dv":
        # the one job of kind "dv" (every table row) and the per-row jobs; a selection (--only)
        # may leave out either
        main = next((s for s in specs if s["kind"] == "dv"), None)
        rec = store.get(main) if main is not None else None
        computed = dict(rec.result) if main is not None and current(rec, main) else {}
        where = dv_row_tables()
        for spec in specs:
            if spec is main:
                continue
            rec = store.get(spec)
            if current(rec, spec) and spec["kind"] == "dv_tropical":
                computed.setdefault("table4", {})[spec["model"]] = {
                    k: v for k, v in rec.result.items()
                    if k not in ("rays", "lineality_space", "maximal_cones", "cone_multiplicities")}
            elif current(rec, spec) and spec["kind"] == "dv_tropical_degree":
                computed.setdefault("tropical_degrees", {})[spec["descriptor"]] = rec.result["deg_Xu_tropical"]
            elif current(rec, spec) and spec["kind"] == "dv_theorem44":
                computed["theorem44"] = rec.result["examples"]
            elif current(rec, spec):
                row = computed.setdefault(where[spec["descriptor"]], {}).setdefault(spec["descriptor"], {})
                row.setdefault("deg_Xu_sections", {})[str(spec["seed"])] = rec.result["deg_Xu_section"]
        return computed, (list(main["seeds"]) if main is not None else sorted({s["seed"] for s in specs if "seed" in s}))
    if paper == "fel":
        def result_of(spec: dict[str, Any]) -> Any:
            rec = store.get(spec)
            return rec.result if current(rec, spec) else None
        return assemble_fel(specs, result_of)
    computed: dict[str, Any] = {}
    seeds: set[int] = set()
    classes: dict[int, list[tuple[dict[str, Any], Any]]] = {}
    for spec in specs:
        rec = store.get(spec)
        ok = current(rec, spec)
        if spec["kind"] in ("rm_class", "rm_classes"):
            classes.setdefault(spec["seed"], []).append((spec, rec.result if ok else None))
        if not ok:
            continue
        computed.setdefault("m2_version", rec.m2_version)
        computed["field"] = f"ZZ/{spec['field']}" if spec["field"] else "QQ"
        if spec["kind"] == "rm":
            computed.setdefault(f"n{spec['n']}", {})[str(spec["seed"])] = rec.result
            seeds.add(spec["seed"])
        elif spec["kind"] in ("rm_class", "rm_classes"):
            continue
        elif spec["kind"] == "rm_interp" and spec["model"] == "rigid":
            computed.setdefault("interp", {}).setdefault(f"multidegrees_n{spec['n']}", {})[str(spec["seed"])] = \
                rec.result
        elif spec["kind"] == "rm_interp":
            computed.setdefault("section4", {}).setdefault(str(spec["seed"]), {})["example14_interp"] = rec.result
        else:
            computed.setdefault("section4", {}).setdefault(str(spec["seed"]), {}).update(rec.result)
    if classes:
        computed.setdefault("interp", {}).update(assemble_classes(classes))
    return computed, sorted(seeds)


def assemble_fel(specs: list[dict[str, Any]], result_of) -> tuple[dict[str, Any], list[int]]:
    """The fel sweep's results: per reading and scenario the summed histograms
    (``readings/<name>/<scenario>``), the default reading's (the first of the specs) also at the
    top level, where the cells of Tables 5-10 look; and one entry per point of the sideways sweep
    (``sideways_sweep``) and per pixel scale of the noise scenario (``pixel_sweep``)."""
    from .feljobs import aggregate
    from .scenes import DEFAULT_SCENE
    by: dict[str, dict[str, list[dict[str, Any]]]] = {}
    points: dict[str, list[dict[str, Any]]] = {}
    seeds: set[int] = set()
    default = next((s["scene"] for s in specs if isinstance(s.get("scene"), str)), None)
    for spec in specs:
        res = result_of(spec)
        if res is None:
            continue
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


def recompute_command(paper: str, specs: list[dict[str, Any]]):
    """For a place like "n2/17/...", the command that recomputes that run alone."""
    by_place = {f"n{s['n']}/{s['seed']}": s for s in specs if s["kind"] == "rm"}
    by_place.update({f"section4/{s['seed']}": s for s in specs if s["kind"] == "rm_section4"})
    by_place.update({f"section4/{s['seed']}/example14_interp": s for s in specs
                     if s["kind"] == "rm_interp" and s["model"] == "unlabeled"})
    # a row by interpolation comes from many class jobs; its one-process equivalent recomputes it
    by_place.update({f"interp/n{n}/{s['seed']}": {"kind": "rm_interp", "model": "table2", "n": n, "seed": s["seed"],
                                                   "field": s["field"], "max_total": 8}
                     for s in specs if s["kind"] == "rm_class" for n in range(s["n"], 8)})
    by_place.update({f"interp/multidegrees_n{s['n']}/{s['seed']}": s for s in specs
                     if s["kind"] == "rm_interp" and s["model"] == "rigid"})
    # a degree-9 row: the job of the classes involving all n cameras (those of fewer are rows above)
    by_place.update({f"interp/n{s['n']}_degree9/{s['seed']}": s for s in specs if s["kind"] == "rm_classes"})

    def command_for(where: str) -> str | None:
        parts = where.split("/")
        spec = by_place.get("/".join(parts[:3])) or by_place.get("/".join(parts[:2]))
        return None if spec is None else f"python3 -m driver job '{canonical(spec)}'"
    if paper == "dv":
        by_place.update({f"{prefix}/{s['descriptor']}/deg_Xu_sections/{s['seed']}": s for s in specs
                         if s["kind"] == "dv_section" for prefix in [dv_row_tables()[s["descriptor"]]]})
        by_place.update({f"table4/{s['model']}/{col}": s for s in specs if s["kind"] == "dv_tropical"
                         for col in ("dim", "lineality", "f_vector", "multiplicities")})
        by_place.update({f"tropical_degrees/{s['descriptor']}": s for s in specs if s["kind"] == "dv_tropical_degree"})
        return lambda where: (f"python3 -m driver job '{canonical(by_place[where])}'" if where in by_place else None)
    return command_for if paper == "rm" else None


def run(paper: str, profile_name: str, *, store_path: Path = DEFAULT_STORE, scheduler: str | None = None,
        workers: int | None = None, batch_size: int = 10, timeout: float = 3600.0,
        memory_mb: int | None = None, progress: bool = True, only: tuple[str, ...] = (),
        log=print) -> SweepStats:
    """Run (or resume) a paper's sweep into the store (only the jobs ``only`` selects, if given)."""
    specs = paper_jobs(paper, profile_name, only)
    if paper != "fel":
        m2_executable()  # a missing M2 is a clear error before any job starts
    if any(s.get("options", {}).get("remark5_ugb") or s["kind"] == "dv_tropical" for s in specs):
        gfan_executable()  # likewise gfan, which Remark 5's jobs run
    name = sweep_name(paper, profile_name)
    with Store(store_path) as store, make_executor(scheduler, workers) as ex:
        log(f"[{paper}] sweep {name}: {len(specs)} jobs" + (f" (--only {' '.join(only)})" if only else "")
            + f", store {store_path}"
            + (f", Dask scheduler {scheduler}" if scheduler else ""))
        t0 = time.monotonic()
        stats = run_sweep(store, name, specs, ex, batch_size=batch_size, timeout=timeout,
                          memory_mb=memory_mb, progress=progress, label=name)
        log(f"[{paper}] {stats.line()} ({time.monotonic() - t0:.0f} s)")
    return stats


def report(paper: str, profile_name: str, out_dir: Path, command: str, *,
           store_path: Path = DEFAULT_STORE, only: tuple[str, ...] = (), log=print) -> dict[str, dict[str, int]]:
    """Compare what the store holds for a paper's sweep with tables/paper/ and write the reports
    (from the jobs ``only`` selects, if given: the other rows read "not computed")."""
    profile = get_profile(profile_name)
    script, tables = get_paper(paper)
    specs = paper_jobs(paper, profile_name, only)
    if not Path(store_path).exists():
        raise DriverError(f"no results store at {store_path}; run `avdriver run --paper {paper}` first")
    selected = {canonical(s) for s in specs}
    with Store(store_path) as store:
        restamp_current(store)
        computed, seeds = assemble(paper, specs, store)
        failed = [r for r in store.records(sweep_name(paper, profile_name))
                  if r.status != "done" and canonical(r.spec) in selected]
    out_dir.mkdir(parents=True, exist_ok=True)
    prov = provenance(profile.name, seeds, command)
    prov["m2_script" if script else "job"] = f"driver/m2/{script}" if script else "driver/feljobs.py"
    prov["store"] = str(store_path)
    # the hash of the files this paper's jobs depend on (provenance.CODE_GROUPS; "code_version"
    # above covers every file): a later change elsewhere leaves these results current
    prov["code_version_of_jobs"] = code_version(paper)
    prov["jobs"] = {"total": len(specs), "failed": len(failed)}
    if only:
        prov["only"] = list(only)
    if computed.get("m2_version"):
        prov["m2_version_of_results"] = computed["m2_version"]
    (out_dir / f"{paper}-computed.json").write_text(json.dumps({"provenance": prov, "computed": computed},
                                                               indent=1, sort_keys=True))
    notes = load_notes("dv" if paper == "fel" else paper)  # the solver experiments belong to DV
    command_for = recompute_command(paper, specs)
    summary: dict[str, dict[str, int]] = {}
    for stem, _prefix in tables:
        table = load_table(PAPER_DIR / f"{stem}.json", _prefix)
        verdicts = compare(table, computed, notes)
        summary[stem] = write_table_report(out_dir, stem, table, verdicts, notes, prov, command_for)
        c = summary[stem]
        log(f"[{paper}] {stem}: {c[OK]} {OK}  {c[BAD]} {BAD}  {c[MISSING]} not computed")
    if "table3_printed_u33" in computed:
        append_printed_u33(out_dir / "dv-table3.md", computed)
    if paper == "dv":
        with Store(store_path) as store:
            write_tropical_fans(out_dir / TROPICAL_FANS, specs, store, prov)
    if paper == "rm":
        append_betti_tables(out_dir / "rm-results.md", computed)
        append_conjecture6(out_dir / "rm-table2.md", computed)
    if paper == "fel":
        from .felreport import append_fel_sections
        append_fel_sections(out_dir, computed, load_table(PAPER_DIR / "dv-solver.json", ""), prov)
    write_summary(out_dir, paper, summary, prov, failed)
    return summary


def reproduce(paper: str, profile_name: str, out_dir: Path, timeout: float, command: str, *,
              store_path: Path = DEFAULT_STORE, scheduler: str | None = None, workers: int | None = None,
              batch_size: int = 10, memory_mb: int | None = None, progress: bool = True,
              only: tuple[str, ...] = (), log=print) -> dict[str, dict[str, int]]:
    """run + report."""
    get_paper(paper)
    get_profile(profile_name)
    run(paper, profile_name, store_path=store_path, scheduler=scheduler, workers=workers,
        batch_size=batch_size, timeout=timeout, memory_mb=memory_mb, progress=progress, only=only, log=log)
    return report(paper, profile_name, out_dir, command, store_path=store_path, only=only, log=log)


def betti_table_text(betti: dict[str, Any]) -> str:
    """A Betti table in Macaulay2's layout: columns are homological degrees, rows degree - column."""
    totals = betti["totals"]
    rows = betti["rows"]
    width = max(len(str(t)) for t in totals) + 1
    lines = ["       " + "".join(f"{i:>{width}}" for i in range(len(totals))),
             "total: " + "".join(f"{t:>{width}}" for t in totals)]
    keys = [int(r) for r in rows]
    for r in range(min(keys), max(keys) + 1):
        row = rows.get(str(r), {})
        lines.append(f"{r:>5}: " + "".join(f"{row.get(str(i), '.'):>{width}}" for i in range(len(totals))))
    return "\n".join(lines)


def append_conjecture6(page: Path, computed: dict[str, Any]) -> None:
    """Conjecture 6's formula (conjecturedGeneratorCount) against every computed count."""
    lines = ["", "## Conjecture 6", "",
             "| n | formula | computed totals (all seeds) | agrees |", "|---|---|---|---|"]
    for key in sorted((k for k in computed if k.startswith("n") and k[1:].isdigit()), key=lambda k: int(k[1:])):
        rows = list(computed[key].values())
        formula = rows[0]["conjecture6"]
        totals = sorted({r["num_gens"] for r in rows})
        lines.append(f"| {key[1:]} | {formula} | {', '.join(map(str, totals))} ({len(rows)} seeds) | "
                     f"{'✓' if totals == [formula] else '✗'} |")
    lines += conjecture6_interp_lines(computed)
    insert_section(page, "\n".join(lines) + "\n")


def paper_class(d: tuple[int, ...]) -> tuple[int, ...]:
    """The paper's class of a multidegree (RigidMultiview's classRepresentative): cameras permuted
    independently on the u and v sides, u and v swapped; the lex-largest member."""
    n = len(d) // 2
    a, b = tuple(sorted(d[:n], reverse=True)), tuple(sorted(d[n:], reverse=True))
    return max(a + b, b + a)


def multidegree_validation_lines(computed: dict[str, Any]) -> list[str]:
    """Every multidegree of total degree <= max_total (n = 2, 3): the interpolation's count of
    minimal generators against the eliminated ideal's for the same cameras (its count per paper
    class, which M2 checked to be constant on the class)."""
    lines: list[str] = []
    interp = computed.get("interp", {})
    for key in sorted(k for k in interp if k.startswith("multidegrees_n")):
        n = int(key.removeprefix("multidegrees_n"))
        for seed, res in sorted(interp[key].items(), key=lambda kv: int(kv[0])):
            elim = computed.get(f"n{n}", {}).get(seed, {}).get("classes")
            if not lines:
                lines += ["", "#### Validation per multidegree (same cameras)", "",
                          "| n | seed | multidegrees | with generators | interpolation = elimination | CPU s |",
                          "|---|---|---|---|---|---|"]
            if elim is None or not elim.get("constant_on_orbits") or res.get("skipped"):
                lines.append(f"| {n} | {seed} | - | - | not comparable (no elimination result, counts not "
                             f"constant on the paper's classes, or skipped pieces) | {res['interp_seconds']} |")
                continue
            bad, total, nonzero = {}, 0, 0
            for t in range(1, res["max_total"] + 1):
                for d in multidegrees(2 * n, t):
                    k = "".join(map(str, d))
                    ours = res["degrees"].get(k, 0)
                    theirs = elim["counts"].get("".join(map(str, paper_class(d))), 0)
                    total += 1
                    nonzero += ours > 0
                    if ours != theirs:
                        bad[k] = (ours, theirs)
            shown = dict(list(bad.items())[:10])
            lines.append(f"| {n} | {seed} | {total} (total degree <= {res['max_total']}) | {nonzero} | "
                         + ("✓" if not bad else f"✗ {len(bad)} differ (ours, elimination): {shown}")
                         + f" | {res['interp_seconds']} |")
    return lines


def conjecture6_interp_lines(computed: dict[str, Any]) -> list[str]:
    """The rows by interpolation (n up to 7), the degree-9 rows, and the validation: for the same
    cameras (randomCameras(n, Seed => s)), the count of every class involving all n cameras equals
    the count of the eliminated ideal's minimal generators in that class."""
    interp = computed.get("interp", {})
    rows = sorted((k for k in interp if k[1:].isdigit()), key=lambda k: int(k[1:]))
    degree9 = sorted(k for k in interp if k.endswith("_degree9"))
    if not rows and not degree9:
        return multidegree_validation_lines(computed)
    lines = ["", "### By interpolation (driver/interp.py, one job per class of multidegrees)"]
    if rows:
        lines += ["", "| n | seed | by total degree | total | most cameras in a generator | all n cameras | jobs | CPU s |",
                  "|---|---|---|---|---|---|---|---|"]
    for key in rows:
        for seed, row in sorted(interp[key].items(), key=lambda kv: int(kv[0])):
            if row["skipped"]:
                lines.append(f"| {key[1:]} | {seed} | {len(row['skipped'])} pieces over the memory cap skipped; "
                             f"at least {row['num_gens_lower_bound']} | - | - | - | {row['jobs']} | "
                             f"{row['interp_seconds']} |")
                continue
            degs = ", ".join(f"{t}: {c}" for t, c in row["by_total_degree"].items())
            lines.append(f"| {key[1:]} | {seed} | {degs} | {row['num_gens']} | {row['max_cameras_involved']} | "
                         f"{row['involving_all']} | {row['jobs']} | {row['interp_seconds']} |")
    for key in degree9:
        for seed, row in interp[key].items():
            count = row["num_gens"] if not row["skipped"] else f"at least {row['num_gens_lower_bound']}"
            settled = f"; {row['certified']} classes settled by the leading-monomial check" if "certified" in row else ""
            skipped = f", {len(row['skipped'])} pieces skipped over the memory cap" if row["skipped"] else ""
            lines.append(f"\nTotal degree 9, n = {key[1:].split('_')[0]}, seed {seed}: {count} minimal "
                         f"generators ({row['jobs']} jobs, {row['interp_seconds']} CPU s{settled}{skipped}).")
    lines += ["", "Limits: the ranks are probabilistic (20 points beyond each rank, one prime 32003), one random "
              "camera set per number of cameras, and only the total degrees listed are examined: evidence for "
              "Conjecture 6, not a proof."]
    lines += multidegree_validation_lines(computed)
    if rows:
        lines += ["", "#### Validation against elimination (same cameras)", "",
                  "| n | seed | classes involving all n cameras | interpolation = elimination |", "|---|---|---|---|"]
    for key in rows:
        for seed, row in sorted(interp[key].items(), key=lambda kv: int(kv[0])):
            elim = computed.get(key, {}).get(seed)
            if elim is None or "classes" not in elim:
                continue
            n = int(key[1:])
            if not elim["classes"].get("constant_on_orbits"):
                lines.append(f"| {n} | {seed} | - | not comparable: the elimination's counts are not constant "
                             "on the paper's classes |")
                continue
            found = {c["class"]: c["count"] for c in row["classes"] if c["cameras"] == n}
            # the elimination reports one count per paper class (orbits of S_n x S_n x Z/2, the
            # count constant on each); each of our classes (S_n x Z/2) lies in one of them
            ours, theirs = {}, {}
            for t in row["totals"]:
                for rep, _ in support_classes(n, t):
                    key_ = "".join(map(str, rep))
                    ours[key_] = found.get(key_, 0)
                    theirs[key_] = elim["classes"]["counts"].get("".join(map(str, paper_class(rep))), 0)
            bad = {k: (ours[k], theirs[k]) for k in ours if ours[k] != theirs[k]}
            nonzero = sum(1 for v in ours.values() if v)
            lines.append(f"| {n} | {seed} | {len(ours)} ({nonzero} with generators) | "
                         + ("✓" if not bad else "✗ (ours, elimination): " + str(bad)) + " |")
    return lines


def append_betti_tables(page: Path, computed: dict[str, Any]) -> None:
    """The computed Betti tables (the seed text merges the n = 2 and n = 3 tables)."""
    lines = ["", "## Computed Betti tables", ""]
    for n in ("n2", "n3"):
        for seed, row in sorted(computed.get(n, {}).items(), key=lambda kv: int(kv[0]))[:1]:
            if "betti" in row:
                lines += [f"{n[1:]} cameras, randomCameras({n[1:]}, Seed => {seed}) over {computed['field']}:", "",
                          "```", betti_table_text(row["betti"]), "```", ""]
    insert_section(page, "\n".join(lines))


def append_printed_u33(page: Path, computed: dict[str, Any]) -> None:
    """Table 3 once more with u_33 exactly as printed in (22), to show which reading fits."""
    lines = ["", "## Variant: u_33 as printed in (22)", "",
             "(22) prints (1,0,1,0) and (0,1,0,1) in u_33, where the product of the two cameras' factors "
             "gives (1,1,0,0) and (0,0,1,1). The table above uses the configuration derived from (22); "
             "with the printed exponent sets the degrees (Proposition 4.2 + Theorem 3.2) would be:", "",
             "| row | degree, derived u_33 | degree, printed u_33 |", "|---|---|---|"]
    for desc, var in sorted(computed["table3_printed_u33"].items()):
        lines.append(f"| `{desc}` | {computed['table3'][desc]['deg_Xu']} | {var['deg_Xu']} |")
    lines.append("")
    insert_section(page, "\n".join(lines))


def write_summary(out_dir: Path, paper: str, summary: dict[str, dict[str, int]], prov: dict[str, Any],
                  failed: list | None = None) -> None:
    path = out_dir / "README.md"
    rows = {}
    if path.exists():  # keep the other papers' lines
        for line in path.read_text().splitlines():
            if line.startswith("| [") and "](" in line:
                rows[line.split("]")[0][3:]] = line
    for stem, c in summary.items():
        profile = prov["profile"] + (f" (--only {' '.join(prov['only'])})" if prov.get("only") else "")
        rows[stem] = f"| [{stem}]({stem}.md) | {c[OK]} | {c[BAD]} | {c[MISSING]} | {profile} | {prov['date']} |"
    text = ["# Reproduced tables", "",
            "Written by `make reproduce-tables` (`avdriver reproduce`). Every number is computed by the",
            "packages; the papers' numbers in `tables/paper/` are only compared against. A ✗ is a",
            "disagreement, explained under Findings in its table's page with an M2 session to rerun.", "",
            "| table | ✓ | ✗ | not computed | profile | date |", "|---|---|---|---|---|---|"]
    text += [rows[k] for k in sorted(rows)]
    text += ["", f"Last run ({paper}): commit `{prov['git_commit']}`, Macaulay2 {prov['m2_version']}, "
             f"{prov['gfan_version']}, seeds {seed_ranges(prov['seeds'])}. Each table page has its own provenance.", ""]
    parts = sorted(d.name for d in out_dir.iterdir() if d.is_dir() and (d / "README.md").exists())
    if parts:
        text += ["Reports of parts of a profile (`avdriver reproduce --only ...`), each in a folder of its own:", ""]
        text += [f"- [{d}]({d}/README.md)" for d in parts] + [""]
    if failed:
        text += [f"Jobs of the {paper} sweep that failed ({len(failed)}; their cells read \"not computed\"; "
                 "`avdriver status` lists them, `avdriver retry` reruns them):", ""]
        text += [f"- `{canonical(r.spec)}`: {r.status} ({r.reason})" for r in failed] + [""]
    path.write_text("\n".join(text))
