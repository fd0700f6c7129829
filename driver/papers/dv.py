"""Distortion Varieties, its algebra sweep: Tables 1-4 and the examples (driver/m2/dv_jobs.m2)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..paperdata import PAPER_DIR, load_table
from ..profiles import get_profile
from ..provenance import code_version
from ..report import insert_section
from ..store import canonical
from . import ResultOf, Spec, Sweep

TABLES = (("dv-table1", "table1"), ("dv-table2", "table2"), ("dv-table3", "table3"),
          ("dv-table4", "table4"), ("dv-examples", "examples"))

#: deg X_[u] by random linear sections (kind dv_section, one job per row and seed): the rows of
#: Tables 1-3 left out per profile (quick: Table 3's three largest, minutes per section each)
DV_SECTIONS: dict[str, dict[str, Any]] = {
    "quick": {"field": 32003, "skip": ["lambda1mu1+E+lambda2mu2", "lambda1mu1f+E+flambda2mu2",
                                       "lambda1mu1+E+flambda2mu2"]},
    "full": {"field": 32003, "skip": []},
}

#: Table 4: the tropical varieties of the four two-view models (kind dv_tropical, gfan), each
#: traversed with the model's coordinate symmetries from a starting cone of its parametrization
DV_TROPICAL_MODELS = ["F", "E", "G", "G'"]
#: deg X_[u] by the method after Theorem 4.4 (kind dv_tropical_degree): the rows of F per profile
#: (Table 3's takes about 8 minutes of vertex enumeration, so only the full profile has it), and
#: rows of G' (our G', the paper's G of Table 4): E+flambda (7 minutes), and the other two (13
#: and 16 minutes); G's f+E+flambda (1380 cones, 13 minutes); G''s f+E+lambda (the minimal
#: problem of Section 5, 7 minutes): all of them in the full profile only, so that the quick
#: profile stays near 20 minutes.  E's rows are left out: trop(E) has 6498 maximal cones, about
#: an hour of vertex enumeration per row
DV_TROPICAL_DEGREES: dict[str, list[str]] = {
    "quick": ["F+lambda", "lambda+F+lambda", "lambda1+F+lambda2"],
    "full": ["F+lambda", "lambda+F+lambda", "lambda1+F+lambda2", "lambda1mu1+F+lambda2mu2",
             "E+flambda", "lambda+E+flambda", "lambda1+E+flambda2", "f+E+flambda", "f+E+lambda"],
}

#: the fans of Table 4 (rays, lineality space, maximal cones, multiplicities) as computed by the
#: dv_tropical jobs, kept in tables/reproduced/ so that `make test` checks them without gfan's
#: traversal (tests/test_tropical_cache.py); `make reproduce-tables` rewrites the file
TROPICAL_FANS = "dv-tropical-fans.json"
FAN_KEYS = ("dim", "lineality", "f_vector", "multiplicities", "symmetries", "rays", "lineality_space",
            "maximal_cones", "cone_multiplicities", "m2_version", "gfan_version", "seconds")
FAN_ONLY = ("rays", "lineality_space", "maximal_cones", "cone_multiplicities")


def dv_row_tables() -> dict[str, str]:
    """Each row of Tables 1-3 (its descriptor) and the computed prefix of its table."""
    return {row["key"]: prefix for stem, prefix in TABLES if prefix in ("table1", "table2", "table3")
            for row in load_table(PAPER_DIR / f"{stem}.json", prefix).rows}


def dv_jobs(profile: str) -> list[Spec]:
    """The DV sweep: one job for the tables and examples, and one dv_section job per row of
    Tables 1-3 and seed (the degree counted on a random linear space); the tropical jobs."""
    prof = get_profile(profile)
    cfg = DV_SECTIONS[prof.name]
    return ([{"kind": "dv", "seeds": list(prof.seeds), "eliminate": prof.eliminate,
              "tables": [prefix for _, prefix in TABLES]}]
            + [{"kind": "dv_section", "descriptor": desc, "seed": seed, "field": cfg["field"]}
               for desc in dv_row_tables() if desc not in cfg["skip"] for seed in prof.seeds]
            + [{"kind": "dv_tropical", "model": m, "symmetry": True, "seed": 0} for m in DV_TROPICAL_MODELS]
            + [{"kind": "dv_tropical_degree", "descriptor": d, "seed": 0} for d in DV_TROPICAL_DEGREES[prof.name]]
            + [{"kind": "dv_theorem44", "seed": 0}])


def assemble_dv(specs: list[Spec], result_of: ResultOf) -> tuple[dict[str, Any], list[int]]:
    """The one job of kind "dv" (every table row) and the per-row jobs; a selection (--only) may
    leave out either."""
    main = next((s for s in specs if s["kind"] == "dv"), None)
    rec = result_of(main) if main is not None else None
    computed: dict[str, Any] = dict(rec.result) if rec is not None else {}
    if rec is not None:
        computed.setdefault("m2_version", rec.m2_version)
    where = dv_row_tables()
    for spec in specs:
        rec = result_of(spec) if spec is not main else None
        if rec is None:
            continue
        if spec["kind"] == "dv_tropical":
            computed.setdefault("table4", {})[spec["model"]] = {
                k: v for k, v in rec.result.items() if k not in FAN_ONLY}
        elif spec["kind"] == "dv_tropical_degree":
            computed.setdefault("tropical_degrees", {})[spec["descriptor"]] = rec.result["deg_Xu_tropical"]
        elif spec["kind"] == "dv_theorem44":
            computed["theorem44"] = rec.result["examples"]
        elif spec["kind"] == "dv_section":
            row = computed.setdefault(where[spec["descriptor"]], {}).setdefault(spec["descriptor"], {})
            row.setdefault("deg_Xu_sections", {})[str(spec["seed"])] = rec.result["deg_Xu_section"]
    seeds = list(main["seeds"]) if main is not None else sorted({s["seed"] for s in specs if "seed" in s})
    return computed, seeds


def recompute_dv(specs: list[Spec]):
    """For a place like "table1/F+lambda/deg_Xu_sections/1", the command that recomputes it."""
    by_place = {f"{dv_row_tables()[s['descriptor']]}/{s['descriptor']}/deg_Xu_sections/{s['seed']}": s
                for s in specs if s["kind"] == "dv_section"}
    by_place.update({f"table4/{s['model']}/{col}": s for s in specs if s["kind"] == "dv_tropical"
                     for col in ("dim", "lineality", "f_vector", "multiplicities")})
    by_place.update({f"tropical_degrees/{s['descriptor']}": s for s in specs if s["kind"] == "dv_tropical_degree"})
    return lambda where: (f"python3 -m driver job '{canonical(by_place[where])}'" if where in by_place else None)


def write_tropical_fans(path: Path, specs: list[Spec], result_of: ResultOf, prov: dict[str, Any]) -> None:
    """The fans of the dv_tropical jobs with a result of the current code, each with the job that
    recomputes it; models without one keep their earlier entry only if the file has it (it is
    never dropped silently: the entry says which code computed it)."""
    code = code_version("dv")
    old = json.loads(path.read_text())["fans"] if path.exists() else {}
    fans: dict[str, Any] = {}
    for spec in specs:
        if spec["kind"] != "dv_tropical":
            continue
        rec = result_of(spec)
        if rec is not None:
            fans[spec["model"]] = {**{k: rec.result[k] for k in FAN_KEYS if k in rec.result},
                                   "m2_version": rec.m2_version or rec.result.get("m2_version"), "code_version": code, "seed": spec["seed"],
                                   "recompute": f"python3 -m driver job '{canonical(spec)}'"}
        elif spec["model"] in old:
            fans[spec["model"]] = old[spec["model"]]
    if fans:
        path.write_text(json.dumps({"provenance": prov, "fans": fans}, sort_keys=True, separators=(",", ":")))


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


def dv_sections(out_dir: Path, computed: dict[str, Any], prov: dict[str, Any], specs: list[Spec],
                result_of: ResultOf) -> None:
    if "table3_printed_u33" in computed and "table3" in computed:
        append_printed_u33(out_dir / "dv-table3.md", computed)
    write_tropical_fans(out_dir / TROPICAL_FANS, specs, result_of, prov)


DV_SWEEP = Sweep("dv", "dv", "algebra", TABLES, dv_jobs, assemble_dv, "driver/m2/dv_jobs.m2",
                 recompute=recompute_dv, sections=dv_sections)
